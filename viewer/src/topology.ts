// The fixed topology of the artificial fish (paper §2.1, Fig. 2), as
// crates/shoal/src/body/topology.rs defines it: node 0 the snout; five rings of four nodes,
// R1 = 1–4 … R5 = 17–20, each numbered top-left, top-right, bottom-right, bottom-left (the
// fish's own left); nodes 21 and 22 the upper and lower tips of the caudal fin; 91 springs,
// 12 of them muscles (the lengthwise springs of the gaps R1→R2, R2→R3, R3→R4).
// test/topology.test.ts checks this list against the Rust one.

export const NODES = 23;
export const SNOUT = 0;
export const TAIL_TOP = 21;
export const TAIL_BOTTOM = 22;
export const RINGS = 5;

/** First node of ring r (0-based: ring 0 is R1). */
export const ring = (r: number): number => 1 + 4 * r;

export interface Spring {
  a: number;
  b: number;
  muscle: boolean;
}

function buildSprings(): Spring[] {
  const s: Spring[] = [];
  const push = (a: number, b: number, muscle = false) => s.push({ a, b, muscle });
  for (let k = 0; k < 4; k++) push(SNOUT, ring(0) + k);
  for (let r = 0; r < RINGS; r++) {
    const o = ring(r);
    for (let k = 0; k < 4; k++) push(o + k, o + ((k + 1) % 4));
    push(o, o + 2);
    push(o + 1, o + 3);
  }
  for (let g = 0; g < 4; g++) {
    const a = ring(g);
    const b = ring(g + 1);
    for (let k = 0; k < 4; k++) push(a + k, b + k, g < 3);
    for (let k = 0; k < 4; k++) {
      const k1 = (k + 1) % 4;
      push(a + k, b + k1);
      push(a + k1, b + k);
    }
  }
  const r5 = ring(4);
  for (let k = 0; k < 4; k++) push(TAIL_TOP, r5 + k);
  for (let k = 0; k < 4; k++) push(TAIL_BOTTOM, r5 + k);
  push(TAIL_TOP, TAIL_BOTTOM);
  return s;
}

/** All 91 springs, in the Rust order. */
export const SPRINGS: readonly Spring[] = buildSprings();
