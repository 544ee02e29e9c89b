// The one place where simulation coordinates (metres, z up: seabed at z = 0, surface at the
// tank depth) become three.js ones (y up). The map (x, y, z) → (x, z, −y) is a rotation, so
// handedness, lengths and angles are kept.

import { Vector3 } from "three";

/** Writes simulation point (x, y, z) into `out` at `o` as three.js coordinates. */
export function toThreeArray(out: Float32Array | number[], o: number, x: number, y: number, z: number): void {
  out[o] = x;
  out[o + 1] = z;
  out[o + 2] = -y;
}

/** Simulation point (x, y, z) as a three.js vector. */
export function toThree(x: number, y: number, z: number, out: Vector3 = new Vector3()): Vector3 {
  return out.set(x, z, -y);
}

/** A three.js point back to simulation coordinates. */
export function fromThree(v: Vector3): [number, number, number] {
  return [v.x, -v.z, v.y];
}
