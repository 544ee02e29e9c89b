// All fishes of a frame in two dynamic meshes (a draw call each), by level of detail: the
// nearest fishes (those at least NEAR_PIXELS long on screen, at most MAX_NEAR of them) each
// a block of VERTS_PER_FISH vertices rewritten every frame from its nodes (fishmesh.ts), and
// every other fish its 23 nodes joined into a low tube (farfish.ts), so that a crowd of
// 10,000 costs a few hundred full skins and a copy of the rest. Plus the spring wireframe of
// Fig. 2 (muscles in another color) in one line-segment mesh.

import {
  BufferAttribute,
  BufferGeometry,
  DoubleSide,
  DynamicDrawUsage,
  LineBasicMaterial,
  LineSegments,
  Mesh,
  MeshStandardMaterial,
  Points,
  PointsMaterial,
  Raycaster,
  Vector3,
} from "three";
import { toThreeArray } from "./coords";
import { FAR_TRIS, FAR_VERTS, farIndices, hideFarFish, writeFarColors, writeFarFish } from "./farfish";
import { fishIndices, TRIS_PER_FISH, VERTS_PER_FISH, writeFish, writeFishColors } from "./fishmesh";
import { FISH_NODES, type Frame, type Header } from "./protocol";
import { SPRINGS } from "./topology";

// Linear RGB, drawn without tone mapping: bright green muscles, pale blue other springs.
const MUSCLE_COLOR = [0.08, 1.0, 0.04];
const SPRING_COLOR = [0.6, 0.8, 1.0];

/** A fish is drawn with its whole skin when it is at least this many pixels long on screen… */
export const NEAR_PIXELS = 12;
/** …and among the MAX_NEAR longest on screen; the others are drawn far (farfish.ts). */
export const MAX_NEAR = 300;

/** Where the view is from, for each fish's size on screen. */
export interface View {
  /** The eye, three.js coordinates. */
  eye: Vector3;
  /** Pixels of the image per radian at its centre: half its height over tan(fov / 2). */
  pixelsPerRadian: number;
}

/** Where one fish is, in three.js coordinates, for cameras, picking and the inspector. */
export interface FishPose {
  id: number;
  species: number;
  centre: Vector3;
  snout: Vector3;
  /** Unit vectors: towards the snout, and the body's up. */
  forward: Vector3;
  up: Vector3;
}

export class FishSchool {
  /** The near fishes' full skins. */
  readonly mesh: Mesh;
  /** Every other fish, drawn far. */
  readonly far: Mesh;
  readonly wire: LineSegments;
  /** The 23 point masses of each body, drawn with the springs (Fig. 2). */
  readonly nodes: Points;
  private readonly geometry = new BufferGeometry();
  private readonly farGeometry = new BufferGeometry();
  private readonly wireGeometry = new BufferGeometry();
  private readonly nodeGeometry = new BufferGeometry();
  private capacity = 0;
  private farCapacity = 0;
  /** Fishes drawn (in frame order, the non-finite left out), and of them the near ones. */
  private count = 0;
  private nearCount = 0;
  /** The fish (index into the poses) each near slot shows. */
  private nearFish = new Int32Array(0);
  /** Who each near slot and each far slot was colored for: id, generation, species. */
  private keys = new Float64Array(0);
  private farKeys = new Float64Array(0);
  /** Each drawn fish's id and species, and its index in the frame. */
  private ids = new Uint32Array(0);
  private species = new Uint32Array(0);
  private order = new Uint32Array(0);
  /** Poses, made when asked for (poseOf) from the nodes of the last update. */
  private poses: (FishPose | undefined)[] = [];
  private posed = new Uint32Array(0);
  private updates = 1;
  /** Drawn fish index by id, made when first asked for after an update. */
  private slotById = new Map<number, number>();
  private slotsMade = false;
  /** Every drawn fish's nodes in three.js coordinates, and its length on screen. */
  private all = new Float32Array(0);
  private size = new Float32Array(0);
  private sorted = new Float32Array(0);

  constructor() {
    const material = new MeshStandardMaterial({ vertexColors: true, roughness: 0.45, metalness: 0.1, side: DoubleSide });
    this.mesh = new Mesh(this.geometry, material);
    this.mesh.frustumCulled = false;
    this.mesh.castShadow = true;
    this.mesh.name = "fishes";
    const farMaterial = new MeshStandardMaterial({ vertexColors: true, roughness: 0.5, metalness: 0.1, side: DoubleSide, flatShading: true });
    this.far = new Mesh(this.farGeometry, farMaterial);
    this.far.frustumCulled = false;
    this.far.name = "far fishes";
    this.mesh.add(this.far);
    this.wire = new LineSegments(this.wireGeometry, new LineBasicMaterial({ vertexColors: true, depthTest: false, transparent: true, toneMapped: false }));
    this.wire.frustumCulled = false;
    this.wire.renderOrder = 10;
    this.wire.visible = false;
    this.nodes = new Points(this.nodeGeometry, new PointsMaterial({ color: 0xffffff, size: 3, sizeAttenuation: false, depthTest: false, toneMapped: false }));
    this.nodes.frustumCulled = false;
    this.nodes.renderOrder = 11;
    this.wire.add(this.nodes);
    this.grow(16);
    this.growFar(16);
  }

  /** Room for `n` near fishes. */
  private grow(n: number): void {
    const cap = Math.max(n, this.capacity * 2);
    regrow(this.geometry, ["position", "normal", "color"], VERTS_PER_FISH, TRIS_PER_FISH, fishIndices, cap);
    const nearFish = new Int32Array(cap);
    nearFish.set(this.nearFish);
    this.nearFish = nearFish;
    this.keys = grown(this.keys, 3 * cap, NaN);
    this.capacity = cap;
  }

  /** Room for `n` fishes in all: the far mesh, the springs and the per-fish scratch. */
  private growFar(n: number): void {
    const cap = Math.max(n, this.farCapacity * 2);
    regrow(this.farGeometry, ["position", "color"], FAR_VERTS, FAR_TRIS, farIndices, cap);

    const wpos = new Float32Array(3 * 2 * SPRINGS.length * cap);
    const wcol = new Float32Array(3 * 2 * SPRINGS.length * cap);
    for (let i = 0; i < cap; i++) {
      SPRINGS.forEach((s, k) => {
        const c = s.muscle ? MUSCLE_COLOR : SPRING_COLOR;
        const o = 6 * (SPRINGS.length * i + k);
        wcol.set(c, o);
        wcol.set(c, o + 3);
      });
    }
    this.wireGeometry.dispose();
    this.wireGeometry.setAttribute("position", dynamic(wpos));
    this.wireGeometry.setAttribute("color", new BufferAttribute(wcol, 3));
    this.nodeGeometry.dispose();
    this.nodeGeometry.setAttribute("position", dynamic(new Float32Array(3 * FISH_NODES * cap)));
    this.all = new Float32Array(3 * FISH_NODES * cap);
    this.size = new Float32Array(cap);
    this.sorted = new Float32Array(cap);
    this.farKeys = grown(this.farKeys, 3 * cap, NaN);
    this.ids = new Uint32Array(cap);
    this.species = new Uint32Array(cap);
    this.order = new Uint32Array(cap);
    this.posed = new Uint32Array(cap);
    this.farCapacity = cap;
  }

  /**
   * Rebuilds every fish's skin (and springs, if shown) from `frame`, each at the level of
   * detail its size on screen seen from `view` asks; without a view, every fish is near.
   */
  update(frame: Frame, header: Header | null, view?: View): void {
    const n = frame.fishes.length;
    if (n > this.farCapacity) this.growFar(n);
    const all = this.all;
    const size = this.size;
    this.slotById.clear();
    this.slotsMade = false;
    // Slots are filled in frame order; a fish with a non-finite node (the world resets such a
    // body) is left out, so that it cannot poison the bounds that picking relies on.
    let drawn = 0;
    const fishes = frame.fishes;
    for (let fi = 0; fi < fishes.length; fi++) {
      const nd = fishes[fi].nodes;
      // A sum of finite f32s is finite in f64; a NaN or an infinity makes it not.
      let sum = 0;
      for (let k = 0; k < 3 * FISH_NODES; k++) sum += nd[k];
      if (!Number.isFinite(sum)) continue;
      const o = 3 * FISH_NODES * drawn;
      for (let k = 0; k < FISH_NODES; k++) toThreeArray(all, o + 3 * k, nd[3 * k], nd[3 * k + 1], nd[3 * k + 2]);
      size[drawn] = view ? screenLength(all, o, view) : Infinity;
      this.order[drawn] = fi;
      drawn++;
    }
    const cut = this.nearCut(drawn);
    let near = 0;
    for (let i = 0; i < drawn; i++) if (size[i] >= cut) near++;
    if (near > this.capacity) this.grow(near);

    const pos = this.geometry.getAttribute("position") as BufferAttribute;
    const nrm = this.geometry.getAttribute("normal") as BufferAttribute;
    const col = this.geometry.getAttribute("color") as BufferAttribute;
    const fpos = this.farGeometry.getAttribute("position") as BufferAttribute;
    const fcol = this.farGeometry.getAttribute("color") as BufferAttribute;
    const wpos = this.wireGeometry.getAttribute("position") as BufferAttribute;
    const posA = pos.array as Float32Array;
    const nrmA = nrm.array as Float32Array;
    const colA = col.array as Float32Array;
    const fposA = fpos.array as Float32Array;
    const fcolA = fcol.array as Float32Array;
    const wA = wpos.array as Float32Array;
    const npos = this.nodeGeometry.getAttribute("position") as BufferAttribute;
    const nA = npos.array as Float32Array;
    const showWire = this.wire.visible;
    let colorsChanged = false;
    let farColorsChanged = false;
    let j = 0;
    for (let i = 0; i < drawn; i++) {
      const f = fishes[this.order[i]];
      this.ids[i] = f.id;
      this.species[i] = f.species;
      const sp = header?.species[f.species];
      const o = 3 * FISH_NODES * i;
      if (size[i] >= cut) {
        writeFish(all.subarray(o, o + 3 * FISH_NODES), posA, nrmA, j * VERTS_PER_FISH);
        if (changeKey(this.keys, j, f)) {
          writeFishColors(colA, j * VERTS_PER_FISH, sp?.colors ?? [], sp?.pattern ?? "plain", f.id);
          colorsChanged = true;
        }
        hideFarFish(all, o, fposA, i * FAR_VERTS);
        this.nearFish[j++] = i;
      } else {
        writeFarFish(all, o, fposA, i * FAR_VERTS);
      }
      if (changeKey(this.farKeys, i, f)) {
        writeFarColors(fcolA, i * FAR_VERTS, sp?.colors ?? []);
        farColorsChanged = true;
      }
      if (showWire) {
        const p = all.subarray(o, o + 3 * FISH_NODES);
        nA.set(p, o);
        let w = 6 * SPRINGS.length * i;
        for (const s of SPRINGS) {
          wA[w++] = p[3 * s.a];
          wA[w++] = p[3 * s.a + 1];
          wA[w++] = p[3 * s.a + 2];
          wA[w++] = p[3 * s.b];
          wA[w++] = p[3 * s.b + 1];
          wA[w++] = p[3 * s.b + 2];
        }
      }
    }
    this.updates++;
    this.count = drawn;
    this.nearCount = near;
    // Shadows of a crowd cost a second pass over every vertex for little to see.
    this.mesh.castShadow = drawn <= 300;
    this.geometry.setDrawRange(0, 3 * TRIS_PER_FISH * near);
    this.farGeometry.setDrawRange(0, near === drawn ? 0 : 3 * FAR_TRIS * drawn);
    this.far.visible = near < drawn;
    pos.needsUpdate = true;
    nrm.needsUpdate = true;
    if (colorsChanged) col.needsUpdate = true;
    if (near < drawn) fpos.needsUpdate = true;
    if (farColorsChanged) fcol.needsUpdate = true;
    this.wireGeometry.setDrawRange(0, 2 * SPRINGS.length * drawn);
    this.nodeGeometry.setDrawRange(0, FISH_NODES * drawn);
    if (showWire) {
      wpos.needsUpdate = true;
      npos.needsUpdate = true;
    }
  }

  /** The least screen length drawn near: NEAR_PIXELS, or higher where more than MAX_NEAR
   * fishes reach it (the MAX_NEAR-th longest; ties may add a few). */
  private nearCut(drawn: number): number {
    let over = 0;
    for (let i = 0; i < drawn; i++) if (this.size[i] >= NEAR_PIXELS) over++;
    if (over <= MAX_NEAR) return NEAR_PIXELS;
    const s = this.sorted.subarray(0, drawn);
    s.set(this.size.subarray(0, drawn));
    s.sort();
    return s[drawn - MAX_NEAR];
  }

  /** Fishes drawn in the last update, and how many of them near. */
  drawnCounts(): { fishes: number; near: number } {
    return { fishes: this.count, near: this.nearCount };
  }

  /** The pose of drawn fish `i`, made from its nodes in the last update. */
  private pose(i: number): FishPose {
    let pose = this.poses[i];
    if (pose && this.posed[i] === this.updates) return pose;
    if (!pose) {
      pose = { id: 0, species: 0, centre: new Vector3(), snout: new Vector3(), forward: new Vector3(), up: new Vector3() };
      this.poses[i] = pose;
    }
    this.posed[i] = this.updates;
    const p = this.all.subarray(3 * FISH_NODES * i, 3 * FISH_NODES * (i + 1));
    pose.id = this.ids[i];
    pose.species = this.species[i];
    // The centre as docs/recording.md defines it: the mean of the 23 nodes.
    pose.centre.set(0, 0, 0);
    for (let k = 0; k < FISH_NODES; k++) pose.centre.x += p[3 * k];
    for (let k = 0; k < FISH_NODES; k++) pose.centre.y += p[3 * k + 1];
    for (let k = 0; k < FISH_NODES; k++) pose.centre.z += p[3 * k + 2];
    pose.centre.divideScalar(FISH_NODES);
    pose.snout.set(p[0], p[1], p[2]);
    // Heading: snout minus the mean of ring R2 (nodes 5–8), as the run summary measures it.
    pose.forward.set(
      p[0] - (p[15] + p[18] + p[21] + p[24]) / 4,
      p[1] - (p[16] + p[19] + p[22] + p[25]) / 4,
      p[2] - (p[17] + p[20] + p[23] + p[26]) / 4,
    );
    pose.forward.normalize();
    // Up: R2's top nodes (5, 6) minus its bottom ones (7, 8).
    pose.up.set(p[15] + p[18] - p[21] - p[24], p[16] + p[19] - p[22] - p[25], p[17] + p[20] - p[23] - p[26]);
    pose.up.addScaledVector(pose.forward, -pose.up.dot(pose.forward)).normalize();
    return pose;
  }

  /** Recolors every fish at the next update (a new header may name other species). */
  resetColors(): void {
    this.keys.fill(NaN);
    this.farKeys.fill(NaN);
  }

  /** Shows the springs; the skin turns translucent so they read as in Fig. 2. */
  setWireframe(on: boolean): void {
    this.wire.visible = on;
    const m = this.mesh.material as MeshStandardMaterial;
    m.transparent = on;
    m.opacity = on ? 0.35 : 1;
    m.depthWrite = !on;
    m.needsUpdate = true;
  }

  /** The pose of fish `id` in the last frame, if it was there. */
  poseOf(id: number): FishPose | null {
    if (!this.slotsMade) {
      for (let i = 0; i < this.count; i++) this.slotById.set(this.ids[i], i);
      this.slotsMade = true;
    }
    const s = this.slotById.get(id);
    return s === undefined ? null : this.pose(s);
  }

  /** Every drawn fish's pose, in frame order. */
  allPoses(): FishPose[] {
    const out: FishPose[] = [];
    for (let i = 0; i < this.count; i++) out.push(this.pose(i));
    return out;
  }

  /** The fish under the ray, by id: the nearest hit of either level of detail. */
  pick(raycaster: Raycaster): number | null {
    if (this.count === 0) return null;
    let best: number | null = null;
    let bestDistance = Infinity;
    if (this.nearCount > 0) {
      this.geometry.computeBoundingSphere();
      for (const h of raycaster.intersectObject(this.mesh, false)) {
        if (h.faceIndex === undefined || h.faceIndex === null) continue;
        const slot = Math.floor(h.faceIndex / TRIS_PER_FISH);
        if (slot < this.nearCount) {
          best = this.ids[this.nearFish[slot]];
          bestDistance = h.distance;
          break;
        }
      }
    }
    if (this.far.visible) {
      this.farGeometry.computeBoundingSphere();
      for (const h of raycaster.intersectObject(this.far, false)) {
        if (h.faceIndex === undefined || h.faceIndex === null) continue;
        const i = Math.floor(h.faceIndex / FAR_TRIS);
        if (i < this.count && h.distance < bestDistance) best = this.ids[i];
        break;
      }
    }
    return best;
  }
}

/** A fish's length on screen, pixels: snout to the upper tail tip over the distance from the
 * eye to its middle (ring R3), nodes `p[o…]` in three.js coordinates. */
function screenLength(p: Float32Array, o: number, view: View): number {
  const lx = p[o] - p[o + 63];
  const ly = p[o + 1] - p[o + 64];
  const lz = p[o + 2] - p[o + 65];
  const mx = p[o + 27] - view.eye.x;
  const my = p[o + 28] - view.eye.y;
  const mz = p[o + 29] - view.eye.z;
  const d = Math.sqrt(mx * mx + my * my + mz * mz);
  return (Math.sqrt(lx * lx + ly * ly + lz * lz) / Math.max(d, 1e-6)) * view.pixelsPerRadian;
}

/** Whether slot `i` of `keys` was colored for another fish than `f`; if so it is now `f`'s. */
function changeKey(keys: Float64Array, i: number, f: { id: number; generation: number; species: number }): boolean {
  const o = 3 * i;
  if (keys[o] === f.id && keys[o + 1] === f.generation && keys[o + 2] === f.species) return false;
  keys[o] = f.id;
  keys[o + 1] = f.generation;
  keys[o + 2] = f.species;
  return true;
}

/** Gives `g` room for `cap` fishes of `verts` vertices and `tris` triangles: its attributes
 * `names` (3 floats a vertex) lengthened with their contents kept, and its index rebuilt. */
function regrow(
  g: BufferGeometry,
  names: string[],
  verts: number,
  tris: number,
  indices: (out: Uint32Array, o: number, base: number) => void,
  cap: number,
): void {
  const kept = names.map((name) => {
    const a = new Float32Array(3 * verts * cap);
    const old = g.getAttribute(name) as BufferAttribute | undefined;
    if (old) a.set(old.array as Float32Array);
    return a;
  });
  const idx = new Uint32Array(3 * tris * cap);
  for (let i = 0; i < cap; i++) indices(idx, 3 * tris * i, verts * i);
  g.dispose();
  names.forEach((name, k) => g.setAttribute(name, dynamic(kept[k])));
  g.setIndex(new BufferAttribute(idx, 1));
}

/** `a` lengthened to `n`, the new room filled with `fill`. */
function grown(a: Float64Array, n: number, fill: number): Float64Array<ArrayBuffer> {
  const b = new Float64Array(n).fill(fill);
  b.set(a.subarray(0, Math.min(a.length, n)));
  return b;
}

const dynamic = (a: Float32Array) => new BufferAttribute(a, 3).setUsage(DynamicDrawUsage);
