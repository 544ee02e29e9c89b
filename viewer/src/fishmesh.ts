// The skin of one fish, rebuilt every frame from its 23 body nodes (paper Fig. 2), so that
// the mesh bends as the spring-mass body does.
//
// The body is a tube through cross-sections: the snout (a point), the five node rings and a
// narrowing peduncle. Each ring of four nodes (top-left, top-right, bottom-right,
// bottom-left) gives a centre and two half-axis vectors; the ellipse c + cos θ·A + sin θ·B
// through them passes exactly through the four nodes when the ring is a parallelogram. The
// centres and half axes are interpolated along a Catmull–Rom spline between the sections,
// with a rounded head and tail. Fins (caudal, dorsal, pectoral, anal) are triangles on the
// nodes and sections, the caudal fin reaching the two tail-tip nodes; two eyes sit on the
// head. Positions are in three.js coordinates (see coords.ts).

import { Color, SRGBColorSpace } from "three";
import { ring, TAIL_BOTTOM, TAIL_TOP } from "./topology";

/** Points around each cross-section. */
export const AROUND = 16;
/** Subdivisions of each key segment: snout→R1, R1→R2, …, R4→R5, R5→peduncle, peduncle→end. */
const SEGMENT_STEPS = [5, 3, 3, 3, 3, 2, 3];
const KEYS = SEGMENT_STEPS.length + 1;
/** Cross-sections along the body. */
export const STATIONS = SEGMENT_STEPS.reduce((a, b) => a + b, 0) + 1;

const EYE_LON = 8;
const EYE_LAT = 3; // rings between the poles
const EYE_VERTS = EYE_LON * EYE_LAT + 2;
const EYE_TRIS = 2 * EYE_LON * EYE_LAT;
const FIN_TRIS = 4 /* caudal */ + 1 /* dorsal */ + 2 /* pectoral */ + 1; /* anal */

export const BODY_VERTS = STATIONS * AROUND;
const BODY_TRIS = (STATIONS - 1) * AROUND * 2;
/** Vertices and triangles of one fish. */
export const VERTS_PER_FISH = BODY_VERTS + 2 * EYE_VERTS + 3 * FIN_TRIS;
export const TRIS_PER_FISH = BODY_TRIS + 2 * EYE_TRIS + FIN_TRIS;
const EYE0 = BODY_VERTS;
const FIN0 = BODY_VERTS + 2 * EYE_VERTS;

/** Where each station lies: key segment and the Catmull–Rom weights of its four keys. */
interface Station {
  seg: number;
  t: number;
  w: [number, number, number, number];
}

const stations: Station[] = [];
for (let seg = 0; seg < SEGMENT_STEPS.length; seg++) {
  const n = SEGMENT_STEPS[seg];
  for (let i = 0; i < n; i++) stations.push(station(seg, i / n));
}
stations.push(station(SEGMENT_STEPS.length - 1, 1));

function station(seg: number, t: number): Station {
  const t2 = t * t;
  const t3 = t2 * t;
  // Uniform Catmull–Rom basis for keys seg−1, seg, seg+1, seg+2.
  return {
    seg,
    t,
    w: [(-t3 + 2 * t2 - t) / 2, (3 * t3 - 5 * t2 + 2) / 2, (-3 * t3 + 4 * t2 + t) / 2, (t3 - t2) / 2],
  };
}

const EYE_DIRS: number[] = (() => {
  // Unit sphere in the eye's frame (out, up, forward): north pole, rings, south pole.
  const d: number[] = [0, 1, 0];
  for (let j = 1; j <= EYE_LAT; j++) {
    const phi = (Math.PI * j) / (EYE_LAT + 1);
    for (let i = 0; i < EYE_LON; i++) {
      const th = (2 * Math.PI * i) / EYE_LON;
      d.push(Math.sin(phi) * Math.cos(th), Math.cos(phi), Math.sin(phi) * Math.sin(th));
    }
  }
  d.push(0, -1, 0);
  return d;
})();

/** The triangle indices of one fish, vertices numbered from `base`. */
export function fishIndices(out: Uint32Array, o: number, base: number): void {
  let k = o;
  for (let s = 0; s < STATIONS - 1; s++) {
    for (let j = 0; j < AROUND; j++) {
      const j1 = (j + 1) % AROUND;
      const a = base + s * AROUND + j;
      const b = base + (s + 1) * AROUND + j;
      const c = base + s * AROUND + j1;
      const d = base + (s + 1) * AROUND + j1;
      // Counter-clockwise seen from outside (tested in test/fishmesh.test.ts).
      out[k++] = a;
      out[k++] = b;
      out[k++] = c;
      out[k++] = b;
      out[k++] = d;
      out[k++] = c;
    }
  }
  for (let e = 0; e < 2; e++) {
    const v0 = base + EYE0 + e * EYE_VERTS;
    const south = v0 + EYE_VERTS - 1;
    const ringV = (j: number, i: number) => v0 + 1 + (j - 1) * EYE_LON + (i % EYE_LON);
    // The two eyes' frames (out, up, forward) are mirror images: the left one winds the other way.
    const t = (a: number, b: number, c: number) => {
      out[k++] = a;
      out[k++] = e === 0 ? c : b;
      out[k++] = e === 0 ? b : c;
    };
    for (let i = 0; i < EYE_LON; i++) {
      t(v0, ringV(1, i + 1), ringV(1, i));
      for (let j = 1; j < EYE_LAT; j++) {
        t(ringV(j, i), ringV(j, i + 1), ringV(j + 1, i));
        t(ringV(j, i + 1), ringV(j + 1, i + 1), ringV(j + 1, i));
      }
      t(south, ringV(EYE_LAT, i), ringV(EYE_LAT, i + 1));
    }
  }
  for (let f = 0; f < 3 * FIN_TRIS; f++) out[k++] = base + FIN0 + f;
}

// Scratch for one fish: key centres (c), half axes (a: sideways, b: up), 3 floats each.
const kc = new Float64Array(3 * KEYS);
const ka = new Float64Array(3 * KEYS);
const kb = new Float64Array(3 * KEYS);
const sc = new Float64Array(3 * STATIONS);
const sa = new Float64Array(3 * STATIONS);
const sb = new Float64Array(3 * STATIONS);

const SQRT2 = Math.SQRT2;
const COS = Float64Array.from({ length: AROUND }, (_, j) => Math.cos((2 * Math.PI * j) / AROUND));
const SIN = Float64Array.from({ length: AROUND }, (_, j) => Math.sin((2 * Math.PI * j) / AROUND));

/**
 * Writes one fish's skin: positions and normals of VERTS_PER_FISH vertices at vertex `v0`
 * of `pos` and `nrm`, from its 23 nodes `p` in three.js coordinates (69 floats).
 */
export function writeFish(p: ArrayLike<number>, pos: Float32Array, nrm: Float32Array, v0: number): void {
  // Keys 1–5: the rings.
  for (let r = 0; r < 5; r++) {
    const tl = 3 * ring(r);
    const tr = tl + 3;
    const br = tl + 6;
    const bl = tl + 9;
    const k = 3 * (r + 1);
    for (let c = 0; c < 3; c++) {
      kc[k + c] = (p[tl + c] + p[tr + c] + p[br + c] + p[bl + c]) / 4;
      ka[k + c] = ((p[tl + c] + p[bl + c] - p[tr + c] - p[br + c]) / 4) * SQRT2;
      kb[k + c] = ((p[tl + c] + p[tr + c] - p[br + c] - p[bl + c]) / 4) * SQRT2;
    }
  }
  // Key 0: the snout, a point with the first ring's axes (scaled to 0 by the head profile).
  // Keys 6 and 7: the peduncle narrowing towards the tail tips' midpoint.
  const t = [(p[3 * TAIL_TOP] + p[3 * TAIL_BOTTOM]) / 2, (p[3 * TAIL_TOP + 1] + p[3 * TAIL_BOTTOM + 1]) / 2, (p[3 * TAIL_TOP + 2] + p[3 * TAIL_BOTTOM + 2]) / 2];
  for (let c = 0; c < 3; c++) {
    kc[c] = p[c];
    ka[c] = ka[3 + c];
    kb[c] = kb[3 + c];
    const r5 = kc[15 + c];
    kc[18 + c] = r5 + 0.25 * (t[c] - r5);
    ka[18 + c] = 0.45 * ka[15 + c];
    kb[18 + c] = 0.4 * kb[15 + c];
    kc[21 + c] = r5 + 0.55 * (t[c] - r5);
    ka[21 + c] = ka[18 + c];
    kb[21 + c] = kb[18 + c];
  }
  // Stations: centre and axes.
  for (let s = 0; s < STATIONS; s++) {
    const st = stations[s];
    const o = 3 * s;
    for (let c = 0; c < 3; c++) {
      let x = 0;
      for (let q = 0; q < 4; q++) {
        // Ends extrapolated: key −1 = 2·key0 − key1, key KEYS = 2·last − previous.
        const i = st.seg - 1 + q;
        const v = i < 0 ? 2 * kc[c] - kc[3 + c] : i >= KEYS ? 2 * kc[3 * (KEYS - 1) + c] - kc[3 * (KEYS - 2) + c] : kc[3 * i + c];
        x += st.w[q] * v;
      }
      sc[o + c] = x;
    }
    // Axes: linear between the keys (a spline would overshoot the small rings), with round
    // ends: tapered from the snout to R1 and from the peduncle to the end.
    const i0 = 3 * st.seg;
    const i1 = 3 * Math.min(st.seg + 1, KEYS - 1);
    let f = 1;
    let u = st.t;
    if (st.seg === 0) {
      f = st.t ** 0.6;
      u = 1;
    } else if (st.seg === KEYS - 2) {
      f = (1 - st.t) ** 0.7;
      u = 0;
    } else {
      // Smooth the profile between rings.
      u = st.t * st.t * (3 - 2 * st.t);
    }
    for (let c = 0; c < 3; c++) {
      sa[o + c] = f * (ka[i0 + c] + u * (ka[i1 + c] - ka[i0 + c]));
      sb[o + c] = f * (kb[i0 + c] + u * (kb[i1 + c] - kb[i0 + c]));
    }
  }
  // Body vertices.
  for (let s = 0; s < STATIONS; s++) {
    const o = 3 * s;
    const ax = sa[o], ay = sa[o + 1], az = sa[o + 2];
    const bx = sb[o], by = sb[o + 1], bz = sb[o + 2];
    const a2 = ax * ax + ay * ay + az * az;
    const b2 = bx * bx + by * by + bz * bz;
    const end = s === 0 || s === STATIONS - 1 || a2 < 1e-16 || b2 < 1e-16;
    // Along the body, for the normals at the pointed ends.
    const n = s === 0 ? 1 : s - 1;
    const m = s === 0 ? 0 : s;
    let tx = sc[3 * n] - sc[3 * m], ty = sc[3 * n + 1] - sc[3 * m + 1], tz = sc[3 * n + 2] - sc[3 * m + 2];
    // Outward at the ends: forward at the snout, backward at the tail.
    if (s === 0 || s === STATIONS - 1) (tx = -tx), (ty = -ty), (tz = -tz);
    // Pointed ends: the outward directions of the neighbouring section, bent towards the tip.
    const q = 3 * (s === 0 ? 1 : STATIONS - 2);
    const qa = 1 / (Math.hypot(sa[q], sa[q + 1], sa[q + 2]) + 1e-30);
    const qb = 1 / (Math.hypot(sb[q], sb[q + 1], sb[q + 2]) + 1e-30);
    const tl = 0.95 / (Math.hypot(tx, ty, tz) + 1e-30);
    const ia = 1 / (a2 + 1e-30);
    const ib = 1 / (b2 + 1e-30);
    for (let j = 0; j < AROUND; j++) {
      const cs = COS[j];
      const sn = SIN[j];
      const v = 3 * (v0 + s * AROUND + j);
      pos[v] = sc[o] + cs * ax + sn * bx;
      pos[v + 1] = sc[o + 1] + cs * ay + sn * by;
      pos[v + 2] = sc[o + 2] + cs * az + sn * bz;
      let nx: number, ny: number, nz: number;
      if (end) {
        nx = 0.3 * (cs * sa[q] * qa + sn * sb[q] * qb) + tx * tl;
        ny = 0.3 * (cs * sa[q + 1] * qa + sn * sb[q + 1] * qb) + ty * tl;
        nz = 0.3 * (cs * sa[q + 2] * qa + sn * sb[q + 2] * qb) + tz * tl;
      } else {
        nx = cs * ax * ia + sn * bx * ib;
        ny = cs * ay * ia + sn * by * ib;
        nz = cs * az * ia + sn * bz * ib;
      }
      const l = 1 / (Math.sqrt(nx * nx + ny * ny + nz * nz) || 1);
      nrm[v] = nx * l;
      nrm[v + 1] = ny * l;
      nrm[v + 2] = nz * l;
    }
  }
  writeEyes(pos, nrm, v0);
  writeFins(p, t, pos, nrm, v0);
}

function unit(x: number, y: number, z: number): [number, number, number] {
  const l = Math.hypot(x, y, z) || 1;
  return [x / l, y / l, z / l];
}

function writeEyes(pos: Float32Array, nrm: Float32Array, v0: number): void {
  // On the head, between the snout and R1: station 3 of the 5 in the first segment.
  const s = 3;
  const o = 3 * s;
  const a = [sa[o], sa[o + 1], sa[o + 2]];
  const b = [sb[o], sb[o + 1], sb[o + 2]];
  const aL = Math.hypot(a[0], a[1], a[2]) + 1e-30;
  const bL = Math.hypot(b[0], b[1], b[2]) + 1e-30;
  const fw = unit(sc[0] - sc[o], sc[1] - sc[o + 1], sc[2] - sc[o + 2]);
  const r = 0.38 * Math.min(aL, bL);
  for (let e = 0; e < 2; e++) {
    const side = e === 0 ? 1 : -1;
    // Centre a little inside the skin, so the eye bulges from it.
    const cx = sc[o] + side * 0.8 * a[0] + 0.3 * b[0];
    const cy = sc[o + 1] + side * 0.8 * a[1] + 0.3 * b[1];
    const cz = sc[o + 2] + side * 0.8 * a[2] + 0.3 * b[2];
    const ox = (side * a[0]) / aL, oy = (side * a[1]) / aL, oz = (side * a[2]) / aL;
    const ux = b[0] / bL, uy = b[1] / bL, uz = b[2] / bL;
    for (let i = 0; i < EYE_VERTS; i++) {
      // Eye frame: (out, up, forward); the pole points out of the head's side.
      const dy = EYE_DIRS[3 * i];
      const dOut = EYE_DIRS[3 * i + 1];
      const dz = EYE_DIRS[3 * i + 2];
      const nx = dOut * ox + dy * ux + dz * fw[0];
      const ny = dOut * oy + dy * uy + dz * fw[1];
      const nz = dOut * oz + dy * uz + dz * fw[2];
      const v = 3 * (v0 + EYE0 + e * EYE_VERTS + i);
      pos[v] = cx + r * nx;
      pos[v + 1] = cy + r * ny;
      pos[v + 2] = cz + r * nz;
      nrm[v] = nx;
      nrm[v + 1] = ny;
      nrm[v + 2] = nz;
    }
  }
}

/** Station point: centre + x·A + y·B of station s. */
function at(s: number, x: number, y: number): [number, number, number] {
  const o = 3 * s;
  return [sc[o] + x * sa[o] + y * sb[o], sc[o + 1] + x * sa[o + 1] + y * sb[o + 1], sc[o + 2] + x * sa[o + 2] + y * sb[o + 2]];
}

function lerp3(p: number[], q: number[], t: number): [number, number, number] {
  return [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), p[2] + t * (q[2] - p[2])];
}

function put(pos: Float32Array, nrm: Float32Array, v: number, q: number[], n: number[]): void {
  pos[3 * v] = q[0];
  pos[3 * v + 1] = q[1];
  pos[3 * v + 2] = q[2];
  nrm[3 * v] = n[0];
  nrm[3 * v + 1] = n[1];
  nrm[3 * v + 2] = n[2];
}

function tri(pos: Float32Array, nrm: Float32Array, v: number, a: number[], b: number[], c: number[]): number {
  const ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
  const wx = c[0] - a[0], wy = c[1] - a[1], wz = c[2] - a[2];
  const n = unit(uy * wz - uz * wy, uz * wx - ux * wz, ux * wy - uy * wx);
  put(pos, nrm, v, a, n);
  put(pos, nrm, v + 1, b, n);
  put(pos, nrm, v + 2, c, n);
  return v + 3;
}

// Station indices of the rings (key k is at the start of segment k).
const keyStation = (k: number) => SEGMENT_STEPS.slice(0, k).reduce((a, b) => a + b, 0);
const S_R1 = keyStation(1);
const S_R2 = keyStation(2);
const S_R3 = keyStation(3);
const S_R4 = keyStation(4);
const S_R5 = keyStation(5);
const S_PED = keyStation(6);
/** The stations of the node rings R1…R5 (where the skin passes through the ring nodes). */
export const RING_STATIONS = [S_R1, S_R2, S_R3, S_R4, S_R5];

function writeFins(p: ArrayLike<number>, tail: number[], pos: Float32Array, nrm: Float32Array, v0: number): void {
  let v = v0 + FIN0;
  // Caudal fin: a forked fan from the peduncle to the two tail tips.
  const top = [p[3 * TAIL_TOP], p[3 * TAIL_TOP + 1], p[3 * TAIL_TOP + 2]];
  const bot = [p[3 * TAIL_BOTTOM], p[3 * TAIL_BOTTOM + 1], p[3 * TAIL_BOTTOM + 2]];
  const root = at(S_PED, 0, 0);
  const rootTop = at(S_R5, 0, 0.9);
  const rootBot = at(S_R5, 0, -0.9);
  const notch = lerp3(root, tail, 0.55);
  v = tri(pos, nrm, v, root, rootTop, top);
  v = tri(pos, nrm, v, root, top, notch);
  v = tri(pos, nrm, v, root, notch, bot);
  v = tri(pos, nrm, v, root, bot, rootBot);
  // Dorsal fin on the back from R2 to R3, swept back.
  const d0 = at(S_R2, 0, 0.9);
  const d1 = at(S_R3 + 1, 0, 0.9);
  const up = at(S_R2 + 2, 0, 1);
  const c2 = at(S_R2 + 2, 0, 0);
  const apex = lerp3(c2, up, 1.9);
  v = tri(pos, nrm, v, d0, apex, d1);
  // Pectoral fins, low on the sides behind the head, angled out and back.
  for (const side of [1, -1]) {
    const f0 = at(S_R1 + 1, side * 0.85, -0.45);
    const f1 = at(S_R1 + 2, side * 0.85, -0.5);
    const tip = at(S_R2, side * 1.9, -1.0);
    v = tri(pos, nrm, v, f0, tip, f1);
  }
  // Anal fin under the tail, from R4 to R5.
  const a0 = at(S_R4, 0, -0.9);
  const a1 = at(S_R5, 0, -0.9);
  const aApex = at(S_R4 + 2, 0, -2.0);
  tri(pos, nrm, v, a0, a1, aApex);
}

/** Dark pattern value in [0, 1] of a skin point (station s, around j) for a pattern name. */
function patternDark(pattern: string, s: number, j: number, seed: number): number {
  const u = s / (STATIONS - 1);
  const side = Math.cos((2 * Math.PI * j) / AROUND); // ±1 on the flanks
  const up = Math.sin((2 * Math.PI * j) / AROUND);
  switch (pattern) {
    case "stripes":
      // A dark lateral line along each flank.
      return u > 0.15 && u < 0.85 && Math.abs(up) < 0.45 && Math.abs(side) > 0.9 ? 1 : 0;
    case "bars":
      // Vertical bands across the back and flanks.
      return u > 0.2 && u < 0.85 && up > -0.4 && Math.sin(u * 28) > 0.3 ? 1 : 0;
    case "spots": {
      if (u < 0.15 || u > 0.9 || up < -0.3) return 0;
      const h = Math.sin((s * 12.9898 + j * 78.233 + seed) * 43758.5453);
      return h - Math.floor(h) > 0.78 ? 1 : 0;
    }
    default:
      return 0;
  }
}

const tmp = new Color();
const tmp2 = new Color();

/** Linear RGB of an sRGB byte triple. */
export function srgbColor(rgb: readonly number[] | undefined, fallback: number): Color {
  const c = new Color();
  if (rgb && rgb.length === 3) c.setRGB(rgb[0] / 255, rgb[1] / 255, rgb[2] / 255, SRGBColorSpace);
  else c.setHex(fallback, SRGBColorSpace);
  return c;
}

/**
 * Writes one fish's vertex colors: body on the back, belly below, the pattern darkened in,
 * fins in the fin color, eyes dark with a light rim.
 */
export function writeFishColors(col: Float32Array, v0: number, colors: readonly (readonly number[])[], pattern: string, seed: number): void {
  const body = srgbColor(colors[0], 0xe8a33d);
  const belly = srgbColor(colors[1] ?? colors[0], 0xf6e7c1);
  const fin = srgbColor(colors[2] ?? colors[0], 0xd9762b);
  for (let s = 0; s < STATIONS; s++) {
    for (let j = 0; j < AROUND; j++) {
      const up = Math.sin((2 * Math.PI * j) / AROUND);
      const k = Math.min(1, Math.max(0, (up + 0.35) / 0.7));
      tmp.copy(belly).lerp(body, k * k * (3 - 2 * k));
      const dark = patternDark(pattern, s, j, seed);
      if (dark > 0) tmp.multiplyScalar(1 - 0.55 * dark);
      const v = 3 * (v0 + s * AROUND + j);
      col[v] = tmp.r;
      col[v + 1] = tmp.g;
      col[v + 2] = tmp.b;
    }
  }
  tmp2.setRGB(0.02, 0.02, 0.03);
  tmp.setRGB(0.85, 0.8, 0.55);
  for (let e = 0; e < 2; e++) {
    for (let i = 0; i < EYE_VERTS; i++) {
      const c = EYE_DIRS[3 * i + 1] > 0.3 ? tmp2 : tmp;
      const v = 3 * (v0 + EYE0 + e * EYE_VERTS + i);
      col[v] = c.r;
      col[v + 1] = c.g;
      col[v + 2] = c.b;
    }
  }
  for (let f = 0; f < 3 * FIN_TRIS; f++) {
    const v = 3 * (v0 + FIN0 + f);
    col[v] = fin.r;
    col[v + 1] = fin.g;
    col[v + 2] = fin.b;
  }
}
