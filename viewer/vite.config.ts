import { defineConfig } from "vitest/config";

// `shoal view` serves dist/ from its own origin, so every asset path is relative.
export default defineConfig({
  base: "./",
  build: { outDir: "dist", emptyOutDir: true, chunkSizeWarningLimit: 1024 },
  test: { include: ["test/**/*.test.ts"], environment: "node" },
});
