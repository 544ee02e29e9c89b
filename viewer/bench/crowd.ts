// The page's JS cost per frame for a crowd, outside the browser: decoding each frame of a
// `.shoal` recording (frame.ts) and rebuilding the fishes' meshes from it (fishes.ts), with
// the eye where the page puts it for the scene (in front of the tank, all of it in view) and
// in the middle of the crowd, and with every fish drawn near (the page before its levels of
// detail). Prints one JSON object. Run by `make bench-viewer`, bundled by esbuild as vite
// bundles the page (run through vite-node instead, its module wrappers make the same code
// several times slower):
//
//   esbuild viewer/bench/crowd.ts --bundle --platform=node --format=esm --outfile=crowd.mjs
//   node crowd.mjs RECORDING [FRAMES]

import { readFileSync } from "node:fs";
import { toThree } from "../src/coords";
import { FishSchool, type View } from "../src/fishes";
import { decodeFrame, parseHeader, type Frame } from "../src/protocol";
import { readScene } from "../src/scene";

const args = process.argv.slice(2);
const [path, framesArg] = args;
if (!path) {
  console.error("usage: crowd.ts RECORDING [FRAMES]");
  process.exit(2);
}
const want = Number(framesArg ?? 60);
const bytes = readFileSync(path);
const dv = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
const headerLen = dv.getUint32(12, true);
const header = parseHeader(new TextDecoder().decode(bytes.subarray(20, 20 + headerLen)));
// The records after the header: payload length, two CRCs, payload (docs/recording.md).
const payloads: Uint8Array[] = [];
for (let at = 20 + headerLen; at + 12 <= bytes.length && payloads.length < want; ) {
  const len = dv.getUint32(at, true);
  payloads.push(bytes.subarray(at + 12, at + 12 + len));
  at += 12 + len;
}
const info = readScene(header.scene, header.scene_format);
const [sx, sy, sz] = info.size;
const d = Math.max(sx, sy, sz);
// The page's viewport: 640 pixels high, a 50° field of view.
const pixelsPerRadian = 320 / Math.tan((25 * Math.PI) / 180);
const only = process.env.CROWD_VIEW;
const allViews: Record<string, View | undefined> = {
  tank: { eye: toThree(sx / 2 - 0.15 * d, -0.75 * d, sz * 0.4 + 0.35 * d), pixelsPerRadian },
  inside: { eye: toThree(sx / 2, sy / 2, sz / 2), pixelsPerRadian },
  all_near: undefined,
};
const views = only ? { [only]: allViews[only] } : allViews;

const ms = (f: () => void): number => {
  const t0 = performance.now();
  f();
  return performance.now() - t0;
};
const median = (xs: number[]): number => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];

let frames: Frame[] = [];
const decode: number[] = [];
for (let rep = 0; rep < 2; rep++) {
  frames = [];
  for (const p of payloads) decode.push(ms(() => frames.push(decodeFrame(p))));
}
const result: Record<string, unknown> = {
  recording: path.split("/").pop(),
  fishes: frames[0].fishes.length,
  frames: frames.length,
  decode_ms: median(decode.slice(payloads.length)),
};
for (const [name, view] of Object.entries(views)) {
  const school = new FishSchool();
  const times: number[] = [];
  // The first pass builds the meshes; the second is the steady cost.
  for (let rep = 0; rep < 2; rep++) for (const f of frames) times.push(ms(() => school.update(f, header, view)));
  const c = school.drawnCounts();
  result[name] = { update_ms: median(times.slice(frames.length)), near: c.near, far: c.fishes - c.near };
}
console.log(JSON.stringify(result));
