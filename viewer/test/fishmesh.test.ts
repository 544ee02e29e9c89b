import { describe, expect, it } from "vitest";
import { toThreeArray } from "../src/coords";
import { BODY_VERTS, fishIndices, RING_STATIONS, STATIONS, AROUND, TRIS_PER_FISH, VERTS_PER_FISH, writeFish } from "../src/fishmesh";
import { decodeFrame, FISH_NODES } from "../src/protocol";
import { ring } from "../src/topology";
import { fixtureBytes } from "./fixtures";

function threeNodes(nodes: Float32Array): Float32Array {
  const p = new Float32Array(3 * FISH_NODES);
  for (let i = 0; i < FISH_NODES; i++) toThreeArray(p, 3 * i, nodes[3 * i], nodes[3 * i + 1], nodes[3 * i + 2]);
  return p;
}

function skin(nodes: Float32Array) {
  const pos = new Float32Array(3 * VERTS_PER_FISH);
  const nrm = new Float32Array(3 * VERTS_PER_FISH);
  writeFish(threeNodes(nodes), pos, nrm, 0);
  return { pos, nrm };
}

const vec = (a: Float32Array, i: number) => [a[3 * i], a[3 * i + 1], a[3 * i + 2]];
const sub = (a: number[], b: number[]) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const dot = (a: number[], b: number[]) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a: number[], b: number[]) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const dist = (a: number[], b: number[]) => Math.hypot(...sub(a, b));

const world = decodeFrame(fixtureBytes("world-step30.bin"));

describe("fish skin from the 23 nodes", () => {
  it("every vertex is finite and the index list covers the vertices", () => {
    const idx = new Uint32Array(3 * TRIS_PER_FISH);
    fishIndices(idx, 0, 0);
    expect(Math.max(...idx)).toBe(VERTS_PER_FISH - 1);
    expect(new Set(idx).size).toBe(VERTS_PER_FISH);
    for (const f of world.fishes) {
      const { pos, nrm } = skin(f.nodes);
      expect(pos.every(Number.isFinite)).toBe(true);
      expect(nrm.every(Number.isFinite)).toBe(true);
    }
  });

  it("passes through the ring nodes, exactly where a ring is a parallelogram", () => {
    for (const f of world.fishes) {
      const p = threeNodes(f.nodes);
      const { pos } = skin(f.nodes);
      RING_STATIONS.forEach((s, r) => {
        const [tl, tr, br, bl] = [0, 1, 2, 3].map((k) => vec(p, ring(r) + k));
        // The ellipse c ± A ± B misses each corner by a quarter of TL + BR − TR − BL.
        const defect = Math.hypot(...sub(sub(tl, tr), sub(bl, br))) / 4;
        // Corners top-left, top-right, bottom-right, bottom-left lie at θ = 45°, 135°, 225°, 315°.
        for (let k = 0; k < 4; k++) {
          const v = vec(pos, s * AROUND + (AROUND / 8) * (2 * k + 1));
          expect(dist(v, vec(p, ring(r) + k)), `ring ${r} corner ${k}`).toBeLessThan(defect * 1.0001 + 1e-6);
        }
      });
    }
  });

  it("faces are wound counter-clockwise seen from outside, as their normals point", () => {
    const idx = new Uint32Array(3 * TRIS_PER_FISH);
    fishIndices(idx, 0, 0);
    for (const f of world.fishes) {
      const { pos, nrm } = skin(f.nodes);
      let bad = 0;
      let checked = 0;
      for (let t = 0; t < TRIS_PER_FISH; t++) {
        const [a, b, c] = [idx[3 * t], idx[3 * t + 1], idx[3 * t + 2]];
        const g = cross(sub(vec(pos, b), vec(pos, a)), sub(vec(pos, c), vec(pos, a)));
        if (Math.hypot(...g) < 1e-14) continue; // degenerate at the pointed ends
        const n = [0, 1, 2].map((k) => nrm[3 * a + k] + nrm[3 * b + k] + nrm[3 * c + k]);
        checked++;
        if (dot(g, n) <= 0) bad++;
      }
      expect(checked).toBeGreaterThan(TRIS_PER_FISH * 0.9);
      expect(bad).toBe(0);
    }
  });

  it("body normals point away from the centre line", () => {
    for (const f of world.fishes) {
      const { pos, nrm } = skin(f.nodes);
      for (let s = 1; s < STATIONS - 1; s++) {
        const c = [0, 1, 2].map((k) => {
          let x = 0;
          for (let j = 0; j < AROUND; j++) x += pos[3 * (s * AROUND + j) + k];
          return x / AROUND;
        });
        for (let j = 0; j < AROUND; j++) {
          const v = s * AROUND + j;
          expect(dot(sub(vec(pos, v), c), vec(nrm, v))).toBeGreaterThan(0);
        }
      }
    }
  });

  it("bends with the nodes: a bent body is not a rigid motion of a straight one", () => {
    // The hand-made frame's fish 0 is straight, fish 1 the same shape with its tail bent.
    const hand = decodeFrame(fixtureBytes("hand-made.bin"));
    const straight = skin(hand.fishes[0].nodes).pos;
    const bent = skin(hand.fishes[1].nodes).pos;
    // Distances from the snout tip to each skin vertex: kept by a rigid motion, not by a bend.
    const d = (pos: Float32Array, v: number) => dist(vec(pos, v), vec(pos, 0));
    const tailVertex = (STATIONS - 2) * AROUND;
    const headVertex = 3 * AROUND;
    expect(Math.abs(d(bent, headVertex) - d(straight, headVertex))).toBeLessThan(1e-4);
    expect(Math.abs(d(straight, tailVertex) - d(bent, tailVertex))).toBeGreaterThan(0.005);
    // Sideways offset of the tail section from the straight body's axis, in metres (three z = −y).
    const tailZ = (pos: Float32Array) => pos[3 * tailVertex + 2];
    expect(Math.abs(tailZ(bent) - tailZ(straight))).toBeGreaterThan(0.03);
    expect(BODY_VERTS).toBe(STATIONS * AROUND);
  });
});
