// End-to-end test of `shoal view` and its page in a real browser: Debian's Chromium,
// headless, driven by playwright-core (no downloaded browser). Run from the repository root
// after `make build` and `npm run build` in viewer/ (the `e2e` make target does both):
//
//   node --test viewer/e2e/view.test.mjs
//
// It starts `target/release/shoal view` on free ports, loads the page and checks what a
// person would see: the page connects, the canvas shows the scene and it moves, the HUD
// counts the fishes, picking a fish (by the test hook and by a click) opens the inspector
// with the server's inspect stream, a habit changed there reaches the server, pause stops
// the frames, the capture button's video decodes (ffprobe, from Debian's ffmpeg), a replay
// scrubs to a frame, and a page speaking another protocol version is told so. Screenshots go
// to test-artifacts/. It also prints the figures of docs/viewer.md (lines starting FIGURE):
// the page's JS time per frame, and the bytes per second streamed for 1,000 fishes at 30
// frames a second.

import { after, before, test } from "node:test";
import assert from "node:assert/strict";
import { spawn, spawnSync } from "node:child_process";
import { mkdirSync, mkdtempSync, rmSync, writeFileSync, existsSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join, resolve } from "node:path";
import { createInterface } from "node:readline";
import { fileURLToPath } from "node:url";
import { chromium } from "playwright-core";
import { CHROMIUM_ARGS } from "../film/chromium.mjs";
import { countStream as countStreamIn } from "./stream.mjs";

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), "../..");
const SHOAL = process.env.SHOAL_BIN ?? join(ROOT, "target/release/shoal");
const CHROMIUM = process.env.CHROMIUM ?? "/usr/bin/chromium";
const FFPROBE = process.env.FFPROBE ?? "ffprobe";
const ARTIFACTS = join(ROOT, "test-artifacts");
const TANK = join(ROOT, "scenes/tank.toml");
const THOUSAND = join(ROOT, "viewer/e2e/thousand.toml");
// The intention names of the protocol (INTENTION_CODES in the shoal crate).
const INTENTIONS = ["none", "avoid", "escape", "school", "eat", "mate", "leave", "wander"];
// Generous: a loaded two-core machine renders with a software GPU.
const SLOW = 120_000;

const servers = [];
let context;
let profile;

/** Starts `shoal view ARGS --port 0`; resolves to its URL once it prints it. */
function startServer(args) {
  const child = spawn(SHOAL, ["view", ...args, "--port", "0"], { stdio: ["ignore", "pipe", "inherit"] });
  servers.push(child);
  return new Promise((ok, fail) => {
    const timer = setTimeout(() => fail(new Error(`shoal view ${args.join(" ")} printed no URL in 60 s`)), 60_000);
    child.on("exit", (code) => fail(new Error(`shoal view ${args.join(" ")} exited with ${code}`)));
    createInterface({ input: child.stdout }).on("line", (line) => {
      const m = line.match(/(http:\/\/\S+)/);
      if (m) {
        clearTimeout(timer);
        ok({ url: m[1], child });
      }
    });
  });
}

function stop(server) {
  server.child.kill();
}

/** Counts, in the page, pixels of the PNG `png` unlike its commonest colour, and pixels
 * unlike those of `other` (a PNG of the same size) when given. */
async function pixelStats(page, png, other) {
  return page.evaluate(
    async ([a, b]) => {
      const load = async (b64) => {
        const img = new Image();
        img.src = `data:image/png;base64,${b64}`;
        await img.decode();
        const c = document.createElement("canvas");
        c.width = img.width;
        c.height = img.height;
        const g = c.getContext("2d");
        g.drawImage(img, 0, 0);
        return g.getImageData(0, 0, c.width, c.height);
      };
      const A = await load(a);
      const px = A.data;
      const n = A.width * A.height;
      // The background: the commonest colour, in buckets of 8 levels per channel.
      const counts = new Map();
      for (let i = 0; i < px.length; i += 4) {
        const k = ((px[i] >> 3) << 10) | ((px[i + 1] >> 3) << 5) | (px[i + 2] >> 3);
        counts.set(k, (counts.get(k) ?? 0) + 1);
      }
      let mode = 0;
      let best = -1;
      for (const [k, v] of counts) if (v > best) [mode, best] = [k, v];
      const bg = [((mode >> 10) & 31) * 8 + 4, ((mode >> 5) & 31) * 8 + 4, (mode & 31) * 8 + 4];
      let foreground = 0;
      for (let i = 0; i < px.length; i += 4) {
        const d = Math.max(Math.abs(px[i] - bg[0]), Math.abs(px[i + 1] - bg[1]), Math.abs(px[i + 2] - bg[2]));
        if (d > 24) foreground++;
      }
      let changed = null;
      if (b) {
        const B = (await load(b)).data;
        changed = 0;
        for (let i = 0; i < px.length; i += 4) {
          const d = Math.max(Math.abs(px[i] - B[i]), Math.abs(px[i + 1] - B[i + 1]), Math.abs(px[i + 2] - B[i + 2]));
          if (d > 24) changed++;
        }
      }
      return { pixels: n, foreground, changed, background: bg, colours: counts.size };
    },
    [png.toString("base64"), other ? other.toString("base64") : null],
  );
}

/** The page's JS time per frame (`window.shoal.meanFrameMs`) over the next `seconds`, with
 * the first frames (mesh building, shader compiling) left out: the mean over the frames
 * drawn in that span, from the running mean and count before and after; and the running mean
 * since the page loaded. */
async function frameTime(page, seconds) {
  const read = () => page.evaluate(() => ({ mean: window.shoal.meanFrameMs, frames: window.shoal.renderedFrames }));
  const a = await read();
  await page.waitForTimeout(seconds * 1000);
  const b = await read();
  const frames = b.frames - a.frames;
  return { steady: (b.mean * b.frames - a.mean * a.frames) / frames, frames, seconds, overall: b.mean, total: b.frames };
}

const describe = (ms) =>
  `${ms.steady.toFixed(2)} ms mean over ${ms.frames} frames drawn in ${ms.seconds} s ` +
  `(${(ms.frames / ms.seconds).toFixed(1)} a second) ` +
  `[${ms.overall.toFixed(2)} ms over all ${ms.total} since the page loaded]`;

async function openPage(url) {
  const page = await context.newPage();
  page.on("pageerror", (e) => console.log(`page error: ${e.message}`));
  await page.goto(url);
  return page;
}

before(async () => {
  assert.ok(existsSync(SHOAL), `${SHOAL} is missing: run make build`);
  assert.ok(existsSync(CHROMIUM), `${CHROMIUM} is missing: apt-get install chromium`);
  mkdirSync(ARTIFACTS, { recursive: true });
  profile = mkdtempSync(join(tmpdir(), "shoal-e2e-"));
  context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1024, height: 640 },
    args: CHROMIUM_ARGS,
  });
});

after(async () => {
  await context?.close();
  for (const s of servers) s.kill();
  if (profile) rmSync(profile, { recursive: true, force: true });
});

test("the live tank: the page connects, draws moving fishes, counts them, inspects and edits one, pauses", { timeout: SLOW * 2 }, async () => {
  const server = await startServer([TANK]);
  const page = await openPage(server.url);
  await page.waitForFunction(() => window.shoal && window.shoal.renderedFrames > 20, null, { timeout: SLOW });
  assert.equal(await page.locator("#banner").isVisible(), false, `banner: ${await page.locator("#banner").textContent()}`);
  await page.waitForFunction(() => document.getElementById("hud-fish")?.textContent?.trim() === "10", null, {
    timeout: 30_000,
  });

  const canvas = page.locator("#view");
  const first = await canvas.screenshot({ path: join(ARTIFACTS, "live-1.png") });
  await page.waitForTimeout(3000);
  const second = await canvas.screenshot({ path: join(ARTIFACTS, "live-2.png") });
  const st = await pixelStats(page, first, second);
  console.log(
    `live view: ${st.foreground} of ${st.pixels} pixels unlike the background ${st.background}, ` +
      `${st.changed} changed in 3 s`,
  );
  // The scene (fishes, rocks, seabed, food) covers far more than 0.5% of the view, and in
  // 3 s of swimming hundreds of pixels change.
  assert.ok(st.foreground > 0.005 * st.pixels, `only ${st.foreground} foreground pixels`);
  assert.ok(st.changed > 200, `only ${st.changed} pixels changed in 3 s`);

  // Picking a fish opens the inspector with its intention, from the server's inspect stream.
  assert.equal(await page.locator("#inspector").isVisible(), false, "the inspector shows before a pick");
  await page.evaluate(() => window.shoal.pickFish(3));
  await page.locator("#inspector").waitFor({ state: "visible", timeout: 10_000 });
  await page.waitForFunction(
    (names) => names.includes(document.getElementById("inspector-intention")?.textContent?.trim()),
    INTENTIONS,
    { timeout: 30_000 },
  );
  const intention = (await page.locator("#inspector-intention").textContent()).trim();
  const species = (await page.locator("#inspector-species").textContent()).trim();
  assert.ok(INTENTIONS.includes(intention), intention);
  assert.equal(species, "default");
  // The server's inspect stream reaches the page: the sex, and the habits become editable.
  await page.waitForFunction(
    () => document.getElementById("inspector-sex")?.textContent?.trim() !== "…" && !document.getElementById("habits")?.disabled,
    null,
    { timeout: 30_000 },
  );
  await page.screenshot({ path: join(ARTIFACTS, "inspector.png") });

  // A habit changed in the inspector is the server's: another client inspecting the same
  // fish is told so.
  await page.selectOption("#habit-light", "dark");
  const seen = await page.evaluate(async () => {
    const ws = new WebSocket(`ws://${location.host}/ws`, ["shoal.v1"]);
    ws.binaryType = "arraybuffer";
    return new Promise((ok) => {
      ws.onopen = () => ws.send(JSON.stringify({ cmd: "inspect", fish: 3 }));
      ws.onmessage = (e) => {
        if (typeof e.data === "string") return ok(e.data);
        const b = new Uint8Array(e.data);
        if (b[0] !== 4) return;
        ws.close();
        ok(JSON.parse(new TextDecoder().decode(b.subarray(1))).habits.likes_light);
      };
      setTimeout(() => ok("no inspect message in 20 s"), 20_000);
    });
  });
  assert.equal(seen, "dark", "the light habit set in the inspector");

  // Pause stops the frames; play brings them back.
  await page.click("#btn-pause");
  await page.waitForTimeout(1000);
  const pausedAt = await page.evaluate(() => window.shoal.frameCount);
  await page.waitForTimeout(2000);
  const stillAt = await page.evaluate(() => window.shoal.frameCount);
  assert.ok(stillAt - pausedAt <= 1, `${stillAt - pausedAt} frames came in 2 s of pause`);
  await page.click("#btn-pause");
  await page.waitForFunction((n) => window.shoal.frameCount > n + 10, stillAt, { timeout: 30_000 });

  // A click on a fish picks it (a fish may hide behind a rock or another: try each).
  await page.click("#inspector-close");
  await page.locator("#inspector").waitFor({ state: "hidden", timeout: 10_000 });
  let clicked = null;
  for (let id = 0; id < 10 && clicked === null; id++) {
    const at = await page.evaluate((id) => window.shoal.fishScreenPosition(id), id);
    if (!at) continue;
    await page.mouse.click(at.x, at.y);
    await page.waitForTimeout(300);
    if (await page.locator("#inspector").isVisible()) clicked = id;
  }
  assert.notEqual(clicked, null, "no click on a fish opened the inspector");
  const picked = Number((await page.locator("#inspector-id").textContent()).trim());
  console.log(`clicked fish ${clicked}, the inspector shows fish ${picked}`);
  assert.ok(picked >= 0 && picked < 10, `inspector of fish ${picked}`);

  const ms = await frameTime(page, 5);
  console.log(`FIGURE page JS time per frame, 10 fishes: ${describe(ms)}`);
  assert.ok(ms.steady > 0 && Number.isFinite(ms.steady), JSON.stringify(ms));
  await page.close();
  stop(server);
});

test("the capture button records a WebM video of the view that ffprobe decodes", { timeout: SLOW }, async () => {
  const server = await startServer([TANK]);
  const page = await openPage(server.url);
  await page.waitForFunction(() => window.shoal && window.shoal.renderedFrames > 5, null, { timeout: SLOW });
  await page.click("#btn-capture");
  await page.waitForTimeout(4000);
  const download = page.waitForEvent("download", { timeout: 30_000 });
  await page.click("#btn-capture");
  const file = join(ARTIFACTS, "capture.webm");
  await (await download).saveAs(file);
  const probe = spawnSync(
    FFPROBE,
    ["-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries", "stream=codec_name,width,height,nb_read_frames", "-of", "json", file],
    { encoding: "utf8" },
  );
  assert.equal(probe.status, 0, `ffprobe: ${probe.stderr}`);
  const stream = JSON.parse(probe.stdout).streams[0];
  console.log(`capture: ${JSON.stringify(stream)}`);
  assert.match(stream.codec_name, /^vp[89]$/);
  const size = await page.evaluate(() => [document.getElementById("view").width, document.getElementById("view").height]);
  assert.deepEqual([stream.width, stream.height], size, "the video is the canvas");
  // 4 s of a moving view: at least a few frames even from a slow software renderer.
  assert.ok(Number(stream.nb_read_frames) >= 5, `${stream.nb_read_frames} frames`);
  await page.close();
  stop(server);
});

test("a replay scrubs to a frame", { timeout: SLOW * 2 }, async () => {
  const rec = join(mkdtempSync(join(tmpdir(), "shoal-e2e-rec-")), "tank-300.shoal");
  const run = spawnSync(SHOAL, ["run", TANK, "--steps", "300", "--quiet", "--out", rec], { stdio: "inherit" });
  assert.equal(run.status, 0, "shoal run failed");
  const server = await startServer(["--replay", rec]);
  const page = await openPage(server.url);
  await page.locator("#scrubber").waitFor({ state: "visible", timeout: SLOW });
  // 300 frames at real time: the replay reaches its last frame (299) and stops there.
  await page.waitForFunction(() => document.getElementById("frame-label")?.textContent?.trim() === "299", null, {
    timeout: SLOW,
  });
  const timeAtEnd = Number(await page.locator("#hud-time").textContent());
  await page.locator("#scrubber").evaluate((el) => {
    el.value = "150";
    el.dispatchEvent(new Event("input", { bubbles: true }));
    el.dispatchEvent(new Event("change", { bubbles: true }));
  });
  await page.waitForFunction(() => document.getElementById("frame-label")?.textContent?.trim() === "150", null, {
    timeout: 30_000,
  });
  // The server sent frame 150 (step 151 of 1/60 s): the simulated time shown goes back.
  await page.waitForFunction(
    () => Math.abs(Number(document.getElementById("hud-time")?.textContent) - 151 / 60) < 0.15,
    null,
    { timeout: 30_000 },
  );
  await page.waitForTimeout(1000);
  assert.equal((await page.locator("#frame-label").textContent()).trim(), "150", "the replay moved on by itself");
  assert.ok(timeAtEnd > 4.5, `time at the end ${timeAtEnd}`);
  await page.screenshot({ path: join(ARTIFACTS, "replay-150.png") });
  await page.close();
  stop(server);
  rmSync(dirname(rec), { recursive: true, force: true });
});

test("off loopback the page opened with the printed token connects, passing it to its WebSocket", { timeout: SLOW }, async () => {
  const server = await startServer([TANK, "--host", "0.0.0.0"]);
  assert.match(server.url, /\/\?token=[0-9a-f]{32}$/, server.url);
  // Opened by a loopback address of the machine (any of its addresses would do).
  const url = server.url.replace("//0.0.0.0:", "//127.0.0.1:");
  const bare = url.replace(/\?token=.*$/, "");
  assert.equal((await fetch(bare)).status, 403, "the page without the token");
  const page = await context.newPage();
  await page.addInitScript(() => {
    const Real = window.WebSocket;
    window.sockets = [];
    window.WebSocket = class extends Real {
      constructor(u, p) {
        super(u, p);
        window.sockets.push(String(u));
      }
    };
  });
  await page.goto(url);
  await page.waitForFunction(() => window.shoal && window.shoal.renderedFrames > 20, null, { timeout: SLOW });
  assert.equal(await page.locator("#banner").isVisible(), false, `banner: ${await page.locator("#banner").textContent()}`);
  const sockets = await page.evaluate(() => window.sockets);
  const token = url.split("?token=")[1];
  assert.ok(sockets.length > 0 && sockets.every((u) => u.endsWith(`/ws?token=${token}`)), sockets.join(", "));
  await page.close();
  stop(server);
});

test("a page offering another protocol version shows the server's reason", { timeout: SLOW }, async () => {
  const server = await startServer([TANK]);
  const page = await context.newPage();
  // This page's WebSocket offers shoal.v0, as a stale page would.
  await page.addInitScript(() => {
    const Real = window.WebSocket;
    window.WebSocket = class extends Real {
      constructor(url) {
        super(url, ["shoal.v0"]);
      }
    };
  });
  await page.goto(server.url);
  await page.locator("#banner").waitFor({ state: "visible", timeout: 30_000 });
  await page.waitForFunction(() => /shoal\.v1/.test(document.getElementById("banner")?.textContent ?? ""), null, {
    timeout: 30_000,
  });
  const text = await page.locator("#banner").textContent();
  assert.match(text, /protocol/i);
  await page.screenshot({ path: join(ARTIFACTS, "mismatch.png") });
  await page.close();
  stop(server);
});

/** What a client of the server at `url` receives in `seconds` (stream.mjs). */
const countStream = (url, seconds, commands = []) => countStreamIn(context, url, seconds, commands);

const mb = (x) => (x / 1e6).toFixed(2);

test("1,000 fishes: bytes per second streamed at 30 frames a second, and the page's time", { timeout: SLOW * 3 }, async () => {
  // A recording of 1,000 fishes with a frame every other step (30 a second) replays at
  // exactly 30 frames a second whatever this machine's speed; the live world is measured too.
  const dir = mkdtempSync(join(tmpdir(), "shoal-e2e-1000-"));
  const rec = join(dir, "thousand.shoal");
  const args = ["run", THOUSAND, "--steps", "1200", "--record-every", "2", "--threads", "2", "--quiet", "--out", rec];
  assert.equal(spawnSync(SHOAL, args, { stdio: "inherit" }).status, 0, "shoal run failed");
  const replay = await startServer(["--replay", rec]);
  console.log(`1,000 fishes: recorded; replaying at ${replay.url}`);

  // The page, drawing 1,000 fishes at 30 frames a second.
  const page = await openPage(replay.url);
  await page.waitForFunction(() => window.shoal && window.shoal.renderedFrames > 5, null, { timeout: SLOW });
  const ms = await frameTime(page, 10);
  // Seen whole from in front of the tank, each fish is a few pixels long: drawn far, from its
  // nodes (farfish.ts), at most 300 with the full skin.
  const drawn = await page.evaluate(() => window.shoal.drawnFishes);
  await page.screenshot({ path: join(ARTIFACTS, "thousand.png") });
  await page.close();
  console.log("1,000 fishes: page measured; counting the replay's stream");

  const seconds = 10;
  const r = await countStream(replay.url, seconds, [{ cmd: "seek", frame: 0 }, { cmd: "play" }]);
  stop(replay);
  console.log("1,000 fishes: counting the live stream");
  const live = await startServer([THOUSAND]);
  const l = await countStream(live.url, seconds);
  stop(live);
  rmSync(dir, { recursive: true, force: true });

  console.log(
    `FIGURE 1,000 fishes, replay: ${mb(r.bytesPerSecond)} MB/s over ${r.seconds.toFixed(1)} s ` +
      `(${r.framesPerSecond.toFixed(1)} frames/s, ${(r.bytesPerFrame / 1e3).toFixed(1)} kB a frame)`,
  );
  console.log(
    `FIGURE 1,000 fishes, live: ${mb(l.bytesPerSecond)} MB/s (${l.framesPerSecond.toFixed(1)} frames/s, ` +
      `${(l.bytesPerFrame / 1e3).toFixed(1)} kB a frame; the server at ${l.status?.steps_per_s?.toFixed(1)} steps/s ` +
      `sending ${l.status?.frames_per_s?.toFixed(1)} frames/s)`,
  );
  console.log(`FIGURE page JS time per frame, 1,000 fishes: ${describe(ms)}; ${drawn.near} of ${drawn.fishes} drawn near`);
  assert.equal(drawn.fishes, 1000, JSON.stringify(drawn));
  assert.ok(drawn.near <= 300, JSON.stringify(drawn));
  writeFileSync(join(ARTIFACTS, "figures-1000.json"), JSON.stringify({ replay: r, live: l, page: ms }, null, 2));
  for (const m of [r, l]) {
    // Never more than the cap: 30 a second, give or take the few that a delayed delivery
    // bunches at either end of the span the client times.
    assert.ok(m.frames <= 30 * m.seconds + 3, `${m.frames} frames in ${m.seconds} s`);
    // 1,000 fishes of 23 quantized nodes: over 69 kB a frame.
    assert.ok(m.bytesPerFrame > 1000 * 23 * 3, `${m.bytesPerFrame} bytes a frame`);
  }
  // The replay costs the server nothing to produce: it keeps up even on a loaded machine.
  assert.ok(r.frames >= 10 * seconds, `the replay streamed only ${r.frames} frames in ${r.seconds} s`);
  assert.ok(ms.steady > 0 && Number.isFinite(ms.steady), JSON.stringify(ms));
});
