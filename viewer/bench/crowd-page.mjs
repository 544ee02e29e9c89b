// The viewer with a crowd, in Debian's headless Chromium (software WebGL): for each
// recording, the frames a WebSocket client receives in 5 s of replay (no page drawing), then
// the page itself for 20 s: animation frames and frames drawn per second, and its JS time per
// drawn frame (`window.shoal.meanFrameMs`: decoding, the meshes, the render call); and for
// `--live SCENE`, the live world's stream. Prints one JSON object. Run by `make bench-viewer`:
//
//   node viewer/bench/crowd-page.mjs [--live SCENE] RECORDING...

import { spawn } from "node:child_process";
import { mkdtempSync, rmSync } from "node:fs";
import { cpus } from "node:os";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { createInterface } from "node:readline";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";
import { CHROMIUM_ARGS } from "../film/chromium.mjs";
import { countStream as countStreamIn } from "../e2e/stream.mjs";

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), "../..");
const SHOAL = process.env.SHOAL_BIN ?? join(ROOT, "target/release/shoal");
const CHROMIUM = process.env.CHROMIUM ?? "/usr/bin/chromium";
// Another build of the page to serve (`shoal view --page`), to compare builds side by side.
const PAGE = process.env.SHOAL_PAGE ? ["--page", process.env.SHOAL_PAGE] : [];

const argv = process.argv.slice(2);
let live = null;
const recordings = [];
for (let i = 0; i < argv.length; i++) {
  if (argv[i] === "--live") live = argv[++i];
  else recordings.push(argv[i]);
}

function startServer(args) {
  const child = spawn(SHOAL, ["view", ...args, ...PAGE, "--port", "0"], { stdio: ["ignore", "pipe", "inherit"] });
  return new Promise((ok, fail) => {
    const timer = setTimeout(() => fail(new Error(`shoal view ${args.join(" ")} printed no URL in 120 s`)), 120_000);
    createInterface({ input: child.stdout }).on("line", (line) => {
      const m = line.match(/(http:\/\/\S+)/);
      if (m) {
        clearTimeout(timer);
        ok({ url: m[1], child });
      }
    });
  });
}

const profile = mkdtempSync(join(tmpdir(), "shoal-bench-viewer-"));
const context = await chromium.launchPersistentContext(profile, {
  executablePath: CHROMIUM,
  headless: true,
  viewport: { width: 1024, height: 640 },
  args: CHROMIUM_ARGS,
});

/** What a client receives in `seconds` of the stream (viewer/e2e/stream.mjs). */
async function countStream(url, seconds, commands) {
  const m = await countStreamIn(context, url, seconds, commands, 120);
  return {
    frames_per_s: m.framesPerSecond,
    mb_per_s: m.bytesPerSecond / 1e6,
    kb_per_frame: m.bytes / m.frames / 1e3,
    server_steps_per_s: m.status?.steps_per_s ?? null,
    server_frames_per_s: m.status?.frames_per_s ?? null,
  };
}

/** The page drawing a replay for `seconds`, kept playing by a client that seeks back to the
 * start every 5 s and leaves. */
async function drawPage(url, seconds) {
  const page = await context.newPage();
  await page.goto(url);
  // The first frames build the meshes and compile the shaders; a page that has not drawn
  // three in two minutes is measured from then on as it is.
  const t0 = Date.now();
  await page.waitForFunction(() => window.shoal && window.shoal.renderedFrames > 2, null, { timeout: 120_000 }).catch(() => {});
  const warmup_s = (Date.now() - t0) / 1000;
  await page.evaluate(() => {
    const go = () => {
      const ws = new WebSocket(`ws://${location.host}/ws`, "shoal.v1");
      ws.binaryType = "arraybuffer";
      ws.onopen = () => {
        ws.send(JSON.stringify({ cmd: "seek", frame: 0 }));
        ws.send(JSON.stringify({ cmd: "play" }));
        setTimeout(() => ws.close(), 200);
      };
    };
    go();
    setInterval(go, 5000);
    window.__raf = 0;
    const f = () => {
      window.__raf++;
      requestAnimationFrame(f);
    };
    requestAnimationFrame(f);
  });
  const read = () =>
    page.evaluate(() => ({ mean: window.shoal.meanFrameMs, drawn: window.shoal.renderedFrames, raf: window.__raf, t: performance.now() }));
  const a = await read();
  await page.waitForTimeout(seconds * 1000);
  const b = await read();
  await page.close();
  const s = (b.t - a.t) / 1000;
  const drawn = b.drawn - a.drawn;
  return {
    warmup_s,
    animation_frames_per_s: (b.raf - a.raf) / s,
    frames_drawn_per_s: drawn / s,
    js_ms_per_drawn_frame: drawn > 0 ? (b.mean * b.drawn - a.mean * a.drawn) / drawn : null,
  };
}

const out = {
  date: new Date().toISOString().slice(0, 10),
  cpu: cpus()[0]?.model ?? "unknown",
  cores: cpus().length,
  chromium: (await context.browser()?.version()) ?? null,
  viewport: [1024, 640],
  replays: {},
};
for (const rec of recordings) {
  const server = await startServer(["--replay", rec]);
  const name = rec.split("/").pop();
  console.error(`bench-viewer: ${name}: the stream`);
  const stream = await countStream(server.url, 5, [{ cmd: "seek", frame: 0 }, { cmd: "play" }]);
  console.error(`bench-viewer: ${name}: the page`);
  const page = await drawPage(server.url, 20);
  server.child.kill();
  out.replays[name] = { stream, page };
  console.error(`bench-viewer: ${name}: ${JSON.stringify(out.replays[name])}`);
}
if (live) {
  const server = await startServer([live]);
  console.error(`bench-viewer: ${live}: the live stream`);
  out.live = { scene: live.split("/").pop(), stream: await countStream(server.url, 10, []) };
  server.child.kill();
}
await context.close();
rmSync(profile, { recursive: true, force: true });
console.log(JSON.stringify(out, null, 2));
