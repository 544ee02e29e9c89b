/// <reference types="node" />
// The page's DOM ids are a contract with the browser tests (docs/viewer-page.md): keep them.
import { readdirSync, readFileSync } from "node:fs";
import { expect, it } from "vitest";

const html = readFileSync(new URL("../index.html", import.meta.url), "utf8");
const main = readFileSync(new URL("../src/main.ts", import.meta.url), "utf8");
// The page's script: main.ts and the modules it wires (the elements are looked up in dom.ts).
const srcDir = new URL("../src/", import.meta.url);
const script = readdirSync(srcDir)
  .filter((f) => f.endsWith(".ts"))
  .map((f) => readFileSync(new URL(f, srcDir), "utf8"))
  .join("\n");
const ids = new Set([...html.matchAll(/\bid="([^"]+)"/g)].map((m) => m[1]));

it("index.html has every id the browser tests use, once each", () => {
  const contract = [
    "view",
    "hud-fish",
    "hud-steps",
    "hud-time",
    "events",
    "inspector",
    "inspector-intention",
    "inspector-behavior",
    "inspector-species",
    "banner",
    "scrubber",
    "frame-label",
    "btn-pause",
    "btn-wireframe",
    "btn-follow",
    "btn-capture",
  ];
  for (const id of contract) expect(ids.has(id), id).toBe(true);
  const all = [...html.matchAll(/\bid="([^"]+)"/g)].map((m) => m[1]);
  expect(all.length).toBe(ids.size);
  expect(html).toMatch(/<canvas id="view">/);
  // Hidden until needed.
  expect(html).toMatch(/<aside id="inspector"[^>]*\bhidden\b/);
  expect(html).toMatch(/<div id="banner"[^>]*\bhidden\b/);
});

it("every id the page's script looks up is in index.html", () => {
  const used = [...script.matchAll(/\$(?:<[^>]+>)?\("([^"]+)"\)/g)].map((m) => m[1]);
  expect(used.length).toBeGreaterThan(30);
  for (const id of used) expect(ids.has(id), id).toBe(true);
});

it("window.shoal offers what the browser tests call", () => {
  for (const name of ["pickFish", "fishScreenPosition", "frameCount", "lastFrameMs", "meanFrameMs"]) {
    expect(main, name).toMatch(new RegExp(`\\b${name}\\b`));
  }
  expect(main).toMatch(/window\.shoal = api;/);
});
