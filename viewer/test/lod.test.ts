// The fishes' two levels of detail (fishes.ts, farfish.ts): which fishes are drawn near, the
// far mesh made of the nodes themselves, and picking through both.
import { describe, expect, it } from "vitest";
import { BufferAttribute, Raycaster, Vector3 } from "three";
import { toThree } from "../src/coords";
import { FAR_TRIS, FAR_VERTS } from "../src/farfish";
import { FishSchool, MAX_NEAR, NEAR_PIXELS, type View } from "../src/fishes";
import { decodeFrame, FISH_NODES, parseHeader, type Frame } from "../src/protocol";
import { fixtureBytes, fixtureText } from "./fixtures";

const header = parseHeader(fixtureText("world-header.json"));
const frame = decodeFrame(fixtureBytes("world-step30.bin"));
// The page's: 640 pixels high, a 50° field of view.
const PPR = 320 / Math.tan((25 * Math.PI) / 180);
// An image an eighth of that: seen from half a metre above fish 0, some of the fixture's six
// fishes are then NEAR_PIXELS long on screen and some are not.
const SMALL = PPR / 8;

/** `frame`'s fishes copied `n` times, copy k moved 3k m along x, with new ids. */
function crowd(n: number): Frame {
  const fishes = [];
  for (let k = 0; k < n; k++) {
    for (const f of frame.fishes) {
      const nodes = f.nodes.slice();
      for (let i = 0; i < FISH_NODES; i++) nodes[3 * i] += 3 * k;
      fishes.push({ ...f, id: fishes.length, nodes });
    }
  }
  return { ...frame, fishes };
}

/** Length on screen of fish `f` seen from `eye`, as fishes.ts measures it. */
function pixels(f: Frame["fishes"][number], eye: Vector3, ppr = SMALL): number {
  const snout = toThree(f.nodes[0], f.nodes[1], f.nodes[2]);
  const tip = toThree(f.nodes[63], f.nodes[64], f.nodes[65]);
  const mid = toThree(f.nodes[27], f.nodes[28], f.nodes[29]);
  return (snout.distanceTo(tip) / mid.distanceTo(eye)) * ppr;
}

describe("levels of detail", () => {
  it("without a view every fish is near, as before levels of detail", () => {
    const school = new FishSchool();
    school.update(frame, header);
    expect(school.drawnCounts()).toEqual({ fishes: frame.fishes.length, near: frame.fishes.length });
    expect(school.far.visible).toBe(false);
  });

  it("a fish is near exactly when it is NEAR_PIXELS long on screen or more", () => {
    const f0 = frame.fishes[0];
    const eye = toThree(f0.nodes[27], f0.nodes[28], f0.nodes[29] + 0.5);
    const view: View = { eye, pixelsPerRadian: SMALL };
    const school = new FishSchool();
    school.update(frame, header, view);
    const expected = frame.fishes.filter((f) => pixels(f, eye) >= NEAR_PIXELS).length;
    expect(expected).toBeGreaterThan(0);
    expect(expected).toBeLessThan(frame.fishes.length);
    expect(school.drawnCounts()).toEqual({ fishes: frame.fishes.length, near: expected });
  });

  it("a far fish's vertices are its nodes; a near fish's far copy has no area", () => {
    const f0 = frame.fishes[0];
    const view: View = { eye: toThree(f0.nodes[27], f0.nodes[28], f0.nodes[29] + 0.5), pixelsPerRadian: SMALL };
    const school = new FishSchool();
    school.update(frame, header, view);
    const pos = school.far.geometry.getAttribute("position") as BufferAttribute;
    frame.fishes.forEach((f, i) => {
      const near = pixels(f, view.eye) >= NEAR_PIXELS;
      for (let k = 0; k < FAR_VERTS; k++) {
        const v = new Vector3().fromBufferAttribute(pos, i * FAR_VERTS + k);
        const want = near ? toThree(f.nodes[0], f.nodes[1], f.nodes[2]) : toThree(f.nodes[3 * k], f.nodes[3 * k + 1], f.nodes[3 * k + 2]);
        expect(v.distanceTo(want), `fish ${f.id} vertex ${k}`).toBeLessThan(1e-6);
      }
    });
    expect(school.far.geometry.drawRange.count).toBe(3 * FAR_TRIS * frame.fishes.length);
  });

  it("at most MAX_NEAR fishes are near, the longest on screen", () => {
    const big = crowd(Math.ceil((3 * MAX_NEAR) / frame.fishes.length));
    // Close above the first copies: far more than MAX_NEAR fishes would be long enough.
    const f0 = big.fishes[0];
    const eye = toThree(f0.nodes[27], f0.nodes[28], f0.nodes[29] + 2);
    const school = new FishSchool();
    school.update(big, header, { eye, pixelsPerRadian: 50 * PPR });
    const sizes = big.fishes.map((f) => pixels(f, eye, 50 * PPR)).sort((a, b) => b - a);
    expect(sizes[MAX_NEAR]).toBeGreaterThan(NEAR_PIXELS);
    const { fishes, near } = school.drawnCounts();
    expect(fishes).toBe(big.fishes.length);
    expect(near).toBeGreaterThanOrEqual(MAX_NEAR);
    // Only fishes exactly as long on screen as the MAX_NEAR-th may be added.
    expect(near).toBeLessThanOrEqual(sizes.filter((s) => s >= sizes[MAX_NEAR - 1] * (1 - 1e-6)).length);
  });

  it("a ray through a far fish picks it, and one through a near fish picks that one", () => {
    const f0 = frame.fishes[0];
    const view: View = { eye: toThree(f0.nodes[27], f0.nodes[28], f0.nodes[29] + 0.5), pixelsPerRadian: SMALL };
    const school = new FishSchool();
    school.update(frame, header, view);
    let far = 0;
    for (const f of frame.fishes) {
      const pose = school.poseOf(f.id)!;
      const side = new Vector3().crossVectors(pose.forward, pose.up).normalize();
      const eye = pose.centre.clone().addScaledVector(side, 1);
      expect(school.pick(new Raycaster(eye, pose.centre.clone().sub(eye).normalize())), `fish ${f.id}`).toBe(f.id);
      if (pixels(f, view.eye) < NEAR_PIXELS) far++;
    }
    expect(far).toBeGreaterThan(0);
  });

  it("a view from afar draws every fish far, and the poses are still the frame's", () => {
    const eye = toThree(0, -1000, 10);
    const school = new FishSchool();
    school.update(frame, header, { eye, pixelsPerRadian: PPR });
    expect(school.drawnCounts().near).toBe(0);
    expect(school.far.visible).toBe(true);
    const f = frame.fishes[1];
    const pose = school.poseOf(f.id)!;
    const mean = new Vector3();
    for (let k = 0; k < FISH_NODES; k++) mean.add(toThree(f.nodes[3 * k], f.nodes[3 * k + 1], f.nodes[3 * k + 2]));
    expect(pose.centre.distanceTo(mean.divideScalar(FISH_NODES))).toBeLessThan(1e-5);
  });
});
