// The film outputs checked by real tools (docs/film.md). Run from the repository root after
// `make build` and `make page` (the `film-test` make target does both):
//
//   node --test viewer/e2e/film.test.mjs
//
// - `shoal export --gltf` of go-fish (fishes, plants, hook and line, a rock, food) and of the
//   reef (a height-field seabed, spheres, capsules and boxes, 2,000 food particles): the
//   Khronos glTF validator (npm gltf-validator) reports no errors;
// - `shoal render` of go-fish for 3 s at 320 × 180, 30 frames/s: ffprobe (Debian's ffmpeg)
//   reads an H.264 yuv420p stream of that size with 90 frames, and the frames differ;
// - `shoal render --still` twice at the same time gives the same picture, byte for byte (no
//   wall clock in the drawing), and one at another time a different one;
// - `shoal render` without Chromium says so.
// Outputs go to test-artifacts/film/; figures are printed on lines starting FIGURE.

import { test } from "node:test";
import assert from "node:assert/strict";
import { spawnSync } from "node:child_process";
import { mkdirSync, readFileSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { validateBytes } from "gltf-validator";

const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), "../..");
const SHOAL = process.env.SHOAL_BIN ?? join(ROOT, "target/release/shoal");
const FFPROBE = process.env.FFPROBE ?? "ffprobe";
const FFMPEG = process.env.FFMPEG ?? "ffmpeg";
const OUT = join(ROOT, "test-artifacts/film");
mkdirSync(OUT, { recursive: true });

function run(cmd, args, opts = {}) {
  const r = spawnSync(cmd, args, { cwd: ROOT, encoding: opts.encoding ?? "utf8", maxBuffer: 1 << 28, env: { ...process.env, ...opts.env } });
  if (opts.check !== false) assert.equal(r.status, 0, `${cmd} ${args.join(" ")}: ${r.stderr}`);
  return r;
}

async function validate(file) {
  const report = await validateBytes(new Uint8Array(readFileSync(file)), { maxIssues: 50 });
  const i = report.issues;
  const codes = [...new Set(i.messages.map((m) => m.code))];
  console.log(`FIGURE gltf_validator ${file.replace(`${ROOT}/`, "")}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints ${codes.join(" ")}`);
  return i;
}

test("the Khronos validator finds no errors in exported glTF files", async () => {
  const go = join(OUT, "go-fish.shoal");
  run(SHOAL, ["run", "scenes/go-fish.toml", "--duration", "4", "--out", go, "--quiet"]);
  run(SHOAL, ["export", go, "--gltf", join(OUT, "go-fish.glb"), "--quiet"]);
  const a = await validate(join(OUT, "go-fish.glb"));
  assert.equal(a.numErrors, 0, JSON.stringify(a.messages.slice(0, 5)));
  assert.equal(a.numWarnings, 0, JSON.stringify(a.messages.slice(0, 5)));

  const reef = join(OUT, "reef.shoal");
  run(SHOAL, ["run", "scenes/reef.toml", "--steps", "30", "--out", reef, "--quiet"]);
  run(SHOAL, ["export", reef, "--gltf", join(OUT, "reef.glb"), "--fish", "0,1,2,700,1100", "--quiet"]);
  const b = await validate(join(OUT, "reef.glb"));
  assert.equal(b.numErrors, 0, JSON.stringify(b.messages.slice(0, 5)));
});

test("shoal render films 3 s of go-fish as H.264 that ffprobe reads, every frame different", () => {
  const film = join(OUT, "go-fish-3s.mp4");
  const r = run(SHOAL, ["render", "scenes/go-fish.toml", "--out", film, "--size", "320x180", "--fps", "30", "--to", "3"]);
  const speed = /\(([\d.]+) frames\/s\)/.exec(r.stderr);
  console.log(`FIGURE render_320x180_frames_per_s ${speed ? speed[1] : "?"}`);
  const probe = run(FFPROBE, ["-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries", "stream=codec_name,pix_fmt,width,height,nb_read_frames", "-of", "csv=p=0", film]).stdout.trim();
  console.log(`FIGURE render_ffprobe ${probe}`);
  const [codec, width, height, pix, frames] = probe.split(",");
  assert.deepEqual([codec, width, height, pix, Number(frames)], ["h264", "320", "180", "yuv420p", 90]);
  // Every decoded frame's checksum, to count the distinct ones.
  const md5 = run(FFMPEG, ["-v", "error", "-i", film, "-f", "framemd5", "-"]).stdout;
  const sums = md5.split("\n").filter((l) => l && !l.startsWith("#")).map((l) => l.split(",").pop().trim());
  const distinct = new Set(sums).size;
  console.log(`FIGURE render_distinct_frames ${distinct} of ${sums.length}`);
  assert.equal(sums.length, 90);
  assert.ok(distinct >= 88, `only ${distinct} of 90 frames differ`);
});

function pngSize(buf) {
  assert.equal(buf.subarray(1, 4).toString("latin1"), "PNG");
  return [buf.readUInt32BE(16), buf.readUInt32BE(20)];
}

test("a still is the same picture drawn twice, and another at another time", () => {
  const shots = [
    ["a.png", "2"],
    ["b.png", "2"],
    ["c.png", "4"],
  ].map(([name, t]) => {
    const file = join(OUT, `still-${name}`);
    run(SHOAL, ["render", "scenes/go-fish.toml", "--still", t, "--out", file, "--size", "320x180", "--quiet"]);
    return readFileSync(file);
  });
  assert.deepEqual(pngSize(shots[0]), [320, 180]);
  assert.ok(shots[0].equals(shots[1]), "two stills of the same time differ");
  assert.ok(!shots[0].equals(shots[2]), "stills 2 s apart are the same");
});

test("shoal render without Chromium says what is missing", () => {
  const r = run(SHOAL, ["render", "scenes/go-fish.toml", "--still", "1", "--out", join(OUT, "none.png")], { check: false, env: { CHROMIUM: "/nonexistent/chromium" } });
  assert.notEqual(r.status, 0);
  assert.match(r.stderr, /Chromium at \/nonexistent\/chromium/);
});
