// The drawing half of `shoal render` (docs/film.md): the viewer's own page, built in
// viewer/dist, in Debian's headless Chromium (never a downloaded browser), driven by
// playwright-core in film mode (`?film`, viewer/src/film.ts).
//
//   node viewer/film/render.mjs --page viewer/dist --size 1280x720
//
// `shoal render` starts it and talks to it over pipes. On stdin come messages, each a
// little-endian u32 length and that many bytes: the server protocol's binary messages
// (type 1 the header, type 2 a frame; docs/viewer.md). For each frame the page draws it at the
// frame's simulated time and this script writes the view as a PNG to stdout, again behind a
// u32 length. It says `ready` on stderr once the page is up; errors go to stderr with exit
// status 1 (2 for a usage error).

import { createServer } from "node:http";
import { existsSync, mkdtempSync, readFileSync, rmSync, statSync } from "node:fs";
import { tmpdir } from "node:os";
import { extname, join, normalize, resolve } from "node:path";
import { CHROMIUM_ARGS } from "./chromium.mjs";

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : dflt;
};
const PAGE = resolve(opt("--page", "viewer/dist"));
const SIZE = opt("--size", "1280x720");
const CHROMIUM = process.env.CHROMIUM ?? "/usr/bin/chromium";
const m = /^(\d+)x(\d+)$/.exec(SIZE);
if (!m) {
  console.error(`render.mjs: --size must be WIDTHxHEIGHT, got ${SIZE}`);
  process.exit(2);
}
const [width, height] = [Number(m[1]), Number(m[2])];
if (!existsSync(join(PAGE, "index.html"))) {
  console.error(`render.mjs: no built page in ${PAGE} (build it with \`make page\`)`);
  process.exit(1);
}
if (!existsSync(CHROMIUM)) {
  console.error(`render.mjs: no Chromium at ${CHROMIUM} (install Debian's: apt-get install chromium; or set CHROMIUM)`);
  process.exit(1);
}
let chromium;
try {
  ({ chromium } = await import("playwright-core"));
} catch (e) {
  console.error(`render.mjs: playwright-core is not installed (run \`npm ci\` in viewer/): ${e.message}`);
  process.exit(1);
}

// The page, served from its directory on a free loopback port (module scripts do not load
// from file: URLs).
const TYPES = { ".html": "text/html", ".js": "text/javascript", ".css": "text/css", ".svg": "image/svg+xml", ".png": "image/png", ".wasm": "application/wasm" };
const server = createServer((req, res) => {
  const path = normalize(decodeURIComponent(new URL(req.url, "http://x").pathname)).replace(/^(\.\.[/\\])+/, "");
  let file = join(PAGE, path);
  if (!file.startsWith(PAGE) || !existsSync(file) || statSync(file).isDirectory()) file = join(PAGE, "index.html");
  res.writeHead(200, { "content-type": TYPES[extname(file)] ?? "application/octet-stream" });
  res.end(readFileSync(file));
});
await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
const url = `http://127.0.0.1:${server.address().port}/?film`;

const profile = mkdtempSync(join(tmpdir(), "shoal-render-"));
let context;
async function close(code) {
  try {
    await context?.close();
  } catch {
    /* already gone */
  }
  server.close();
  rmSync(profile, { recursive: true, force: true });
  process.exit(code);
}
process.on("SIGTERM", () => close(1));

try {
  context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width, height },
    deviceScaleFactor: 1,
    args: CHROMIUM_ARGS,
  });
  const page = context.pages()[0] ?? (await context.newPage());
  const pageErrors = [];
  page.on("pageerror", (e) => pageErrors.push(e.message));
  await page.goto(url);
  await page.waitForFunction(() => window.shoalFilm !== undefined, null, { timeout: 60_000 });
  const webgl = await page.evaluate(() => window.shoal.webgl);
  if (!webgl) throw new Error("the page has no WebGL in this Chromium, so it cannot draw");
  console.error("ready");

  // Messages in, PNGs out, one at a time.
  let buf = Buffer.alloc(0);
  let header = false;
  let said = null;
  const out = process.stdout;
  const write = (b) => new Promise((ok) => (out.write(b) ? ok() : out.once("drain", ok)));
  for await (const chunk of process.stdin) {
    buf = Buffer.concat([buf, chunk]);
    while (buf.length >= 4) {
      const n = buf.readUInt32LE(0);
      if (buf.length < 4 + n) break;
      const msg = buf.subarray(4, 4 + n);
      buf = buf.subarray(4 + n);
      const r = await page.evaluate((b64) => window.shoalFilm.message(b64), msg.toString("base64"));
      if (pageErrors.length) throw new Error(`the page failed: ${pageErrors.join("; ")}`);
      if (msg[0] === 1) {
        header = true;
        continue;
      }
      if (!header) throw new Error("a frame came before the header");
      // The page draws on when it has something to say (a scene it cannot read: the fishes
      // without the seabed and rocks); say it once.
      if (r.banner && r.banner !== said) console.error(`warning: the page says: ${(said = r.banner)}`);
      const png = await page.screenshot({ type: "png", animations: "disabled", caret: "hide" });
      const len = Buffer.alloc(4);
      len.writeUInt32LE(png.length, 0);
      await write(len);
      await write(png);
    }
  }
  await close(0);
} catch (e) {
  console.error(`render.mjs: ${e.message}`);
  await close(1);
}
