// The inspector's habit controls, as numbers the sliders hold and the values sent in a
// `habits` command: the paper's §4.1 "simple user interface" (likes darkness, schooling,
// ravenous appetite, fickle ↔ devoted, timid ↔ courageous).

/** Digestion rate p₀ on the slider's [0, 1], logarithmic from 10⁻⁴ to 10⁻¹ per step. */
export const P0_MIN = 1e-4;
export const P0_MAX = 1e-1;
/** The paper's nominal p₀, and the rate it calls ravenous. */
export const P0_NOMINAL = 0.00067;
export const P0_RAVENOUS = 0.005;

export function p0FromSlider(v: number): number {
  return P0_MIN * (P0_MAX / P0_MIN) ** Math.min(1, Math.max(0, v));
}

export function sliderFromP0(p0: number): number {
  if (!(p0 > 0)) return 0;
  return Math.min(1, Math.max(0, Math.log(p0 / P0_MIN) / Math.log(P0_MAX / P0_MIN)));
}

export function p0Label(p0: number): string {
  const tag = p0 >= P0_RAVENOUS ? " ravenous" : p0 <= P0_NOMINAL * 1.05 ? " nominal" : "";
  return `${p0.toPrecision(2)}${tag}`;
}

export function persistenceLabel(bl: number): string {
  return `${bl.toFixed(1)} BL ${bl < 0.3 ? "fickle" : bl >= 3 ? "devoted" : ""}`.trim();
}

/** Server's accepted half extents of the sensitivity box, body lengths. */
const BOX_MIN = 0.01;
const BOX_MAX = 10;

/**
 * The sensitivity box for a caution setting c in [−1, 1]: the fish's box when picked scaled by
 * 2^c (a larger box is timid: it reacts to obstacles farther off; a tight one courageous).
 */
export function scaledBox(base: readonly [number, number, number], c: number): [number, number, number] {
  const s = 2 ** Math.min(1, Math.max(-1, c));
  return base.map((v) => Math.min(BOX_MAX, Math.max(BOX_MIN, v * s))) as [number, number, number];
}

export function cautionLabel(c: number): string {
  const s = 2 ** c;
  return `×${s.toFixed(2)} ${c > 0.3 ? "timid" : c < -0.3 ? "courageous" : ""}`.trim();
}
