// The far level of detail of a fish: its 23 body nodes themselves as the vertices (paper
// Fig. 2), joined into two crossed ribbons along the diagonals of its rings, from the snout
// through rings R1, R3 and R5 to the two caudal-fin tips, so that it has a silhouette from
// any side. A fish a few pixels long looks the same drawn this way as with the full skin of
// fishmesh.ts (444 vertices, 808 triangles) at a twentieth of the vertices and a sixtieth of
// the triangles, and with no arithmetic: its positions are the nodes, copied, and its normals
// come from the screen-space derivatives of the flat-shaded material.

import { Color } from "three";
import { srgbColor } from "./fishmesh";
import { ring, RINGS, SNOUT, TAIL_BOTTOM, TAIL_TOP } from "./topology";
import { FISH_NODES } from "./frame";

/** Vertices of one far fish: its nodes. */
export const FAR_VERTS = FISH_NODES;

function buildTriangles(): number[] {
  const t: number[] = [];
  // Ring order: top-left, top-right, bottom-right, bottom-left; the diagonals are (0, 2), (1, 3).
  const chain = [ring(0), ring(2), ring(RINGS - 1)];
  for (const d of [0, 1]) {
    t.push(SNOUT, chain[0] + d, chain[0] + d + 2);
    for (let c = 0; c + 1 < chain.length; c++) {
      const a = chain[c] + d;
      const b = chain[c + 1] + d;
      t.push(a, b, b + 2, a, b + 2, a + 2);
    }
    // The upper corner of R5's diagonal to the upper tip, the lower to the lower.
    const e = chain[chain.length - 1] + d;
    t.push(e, TAIL_TOP, TAIL_BOTTOM, e, TAIL_BOTTOM, e + 2);
  }
  return t;
}

const TRIANGLES = buildTriangles();
/** Triangles of one far fish. */
export const FAR_TRIS = TRIANGLES.length / 3;

/** Writes the triangle indices of the far fish whose first vertex is `base`, from `out[o]`. */
export function farIndices(out: Uint32Array, o: number, base: number): void {
  for (let i = 0; i < TRIANGLES.length; i++) out[o + i] = base + TRIANGLES[i];
}

/** The far fish at vertex `v0`: the nodes `p[o…]` (three.js coordinates) copied as they are. */
export function writeFarFish(p: Float32Array, o: number, pos: Float32Array, v0: number): void {
  const d = 3 * v0 - o;
  for (let k = o; k < o + 3 * FAR_VERTS; k++) pos[k + d] = p[k];
}

/** Hides the far fish at vertex `v0` (its near copy is drawn): every vertex on the snout
 * `p[o…]`, so that each triangle has no area and is neither rasterized nor hit by a ray. */
export function hideFarFish(p: Float32Array, o: number, pos: Float32Array, v0: number): void {
  const d = 3 * v0;
  for (let k = 0; k < FAR_VERTS; k++) {
    pos[d + 3 * k] = p[o];
    pos[d + 3 * k + 1] = p[o + 1];
    pos[d + 3 * k + 2] = p[o + 2];
  }
}

const tmp = new Color();

/** The far fish's colors: body on the upper nodes, belly on the lower, fin on the tips, as
 * the near skin (fishmesh.ts) colors the same places. */
export function writeFarColors(col: Float32Array, v0: number, colors: readonly (readonly number[])[]): void {
  const body = srgbColor(colors[0], 0xe8a33d);
  const belly = srgbColor(colors[1] ?? colors[0], 0xf6e7c1);
  const fin = srgbColor(colors[2] ?? colors[0], 0xd9762b);
  for (let k = 0; k < FAR_VERTS; k++) {
    // Ring nodes 0, 1 of each ring are its top, 2, 3 its bottom; the snout sits between.
    const inRing = (k - 1) % 4;
    if (k === TAIL_TOP || k === TAIL_BOTTOM) tmp.copy(fin);
    else if (k === SNOUT) tmp.copy(belly).lerp(body, 0.5);
    else tmp.copy(inRing < 2 ? body : belly);
    const v = 3 * (v0 + k);
    col[v] = tmp.r;
    col[v + 1] = tmp.g;
    col[v + 2] = tmp.b;
  }
}
