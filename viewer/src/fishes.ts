// All fishes of a frame in one dynamic mesh (one draw call): each fish a block of
// VERTS_PER_FISH vertices rewritten every frame from its nodes (fishmesh.ts), plus the
// spring wireframe of Fig. 2 (muscles in another color) in one line-segment mesh.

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
import { fishIndices, TRIS_PER_FISH, VERTS_PER_FISH, writeFish, writeFishColors } from "./fishmesh";
import { FISH_NODES, type Frame, type Header } from "./protocol";
import { SPRINGS } from "./topology";

// Linear RGB, drawn without tone mapping: bright green muscles, pale blue other springs.
const MUSCLE_COLOR = [0.08, 1.0, 0.04];
const SPRING_COLOR = [0.6, 0.8, 1.0];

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
  readonly mesh: Mesh;
  readonly wire: LineSegments;
  /** The 23 point masses of each body, drawn with the springs (Fig. 2). */
  readonly nodes: Points;
  private readonly geometry = new BufferGeometry();
  private readonly wireGeometry = new BufferGeometry();
  private readonly nodeGeometry = new BufferGeometry();
  private capacity = 0;
  private count = 0;
  private keys: string[] = [];
  private poses: FishPose[] = [];
  private slotById = new Map<number, number>();
  private readonly p = new Float32Array(3 * FISH_NODES);

  constructor() {
    const material = new MeshStandardMaterial({ vertexColors: true, roughness: 0.45, metalness: 0.1, side: DoubleSide });
    this.mesh = new Mesh(this.geometry, material);
    this.mesh.frustumCulled = false;
    this.mesh.castShadow = true;
    this.mesh.name = "fishes";
    this.wire = new LineSegments(this.wireGeometry, new LineBasicMaterial({ vertexColors: true, depthTest: false, transparent: true, toneMapped: false }));
    this.wire.frustumCulled = false;
    this.wire.renderOrder = 10;
    this.wire.visible = false;
    this.nodes = new Points(this.nodeGeometry, new PointsMaterial({ color: 0xffffff, size: 3, sizeAttenuation: false, depthTest: false, toneMapped: false }));
    this.nodes.frustumCulled = false;
    this.nodes.renderOrder = 11;
    this.wire.add(this.nodes);
    this.grow(16);
  }

  private grow(n: number): void {
    const cap = Math.max(n, this.capacity * 2);
    const pos = new Float32Array(3 * VERTS_PER_FISH * cap);
    const nrm = new Float32Array(3 * VERTS_PER_FISH * cap);
    const col = new Float32Array(3 * VERTS_PER_FISH * cap);
    const old = this.geometry.getAttribute("position") as BufferAttribute | undefined;
    if (old) {
      pos.set(old.array as Float32Array);
      nrm.set(this.geometry.getAttribute("normal").array as Float32Array);
      col.set(this.geometry.getAttribute("color").array as Float32Array);
    }
    const idx = new Uint32Array(3 * TRIS_PER_FISH * cap);
    for (let i = 0; i < cap; i++) fishIndices(idx, 3 * TRIS_PER_FISH * i, VERTS_PER_FISH * i);
    const attr = (a: Float32Array) => new BufferAttribute(a, 3).setUsage(DynamicDrawUsage);
    this.geometry.dispose();
    this.geometry.setAttribute("position", attr(pos));
    this.geometry.setAttribute("normal", attr(nrm));
    this.geometry.setAttribute("color", attr(col));
    this.geometry.setIndex(new BufferAttribute(idx, 1));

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
    this.wireGeometry.setAttribute("position", attr(wpos));
    this.wireGeometry.setAttribute("color", new BufferAttribute(wcol, 3));
    this.nodeGeometry.dispose();
    this.nodeGeometry.setAttribute("position", attr(new Float32Array(3 * FISH_NODES * cap)));
    this.capacity = cap;
  }

  /** Rebuilds every fish's skin (and springs, if shown) from `frame`. */
  update(frame: Frame, header: Header | null): void {
    const n = frame.fishes.length;
    if (n > this.capacity) this.grow(n);
    const pos = this.geometry.getAttribute("position") as BufferAttribute;
    const nrm = this.geometry.getAttribute("normal") as BufferAttribute;
    const col = this.geometry.getAttribute("color") as BufferAttribute;
    const wpos = this.wireGeometry.getAttribute("position") as BufferAttribute;
    const posA = pos.array as Float32Array;
    const nrmA = nrm.array as Float32Array;
    const colA = col.array as Float32Array;
    const wA = wpos.array as Float32Array;
    const npos = this.nodeGeometry.getAttribute("position") as BufferAttribute;
    const nA = npos.array as Float32Array;
    const showWire = this.wire.visible;
    let colorsChanged = false;
    this.slotById.clear();
    const p = this.p;
    // Slots are filled in frame order; a fish with a non-finite node (the world resets such a
    // body) is left out, so that it cannot poison the bounds that picking relies on.
    let i = 0;
    for (const f of frame.fishes) {
      const nd = f.nodes;
      let finite = true;
      for (let k = 0; k < 3 * FISH_NODES; k++) finite &&= Number.isFinite(nd[k]);
      if (!finite) continue;
      for (let k = 0; k < FISH_NODES; k++) toThreeArray(p, 3 * k, nd[3 * k], nd[3 * k + 1], nd[3 * k + 2]);
      writeFish(p, posA, nrmA, i * VERTS_PER_FISH);
      const key = `${f.id}/${f.generation}/${f.species}`;
      if (this.keys[i] !== key) {
        const sp = header?.species[f.species];
        writeFishColors(colA, i * VERTS_PER_FISH, sp?.colors ?? [], sp?.pattern ?? "plain", f.id);
        this.keys[i] = key;
        colorsChanged = true;
      }
      if (showWire) {
        nA.set(p, 3 * FISH_NODES * i);
        let o = 6 * SPRINGS.length * i;
        for (const s of SPRINGS) {
          wA[o++] = p[3 * s.a];
          wA[o++] = p[3 * s.a + 1];
          wA[o++] = p[3 * s.a + 2];
          wA[o++] = p[3 * s.b];
          wA[o++] = p[3 * s.b + 1];
          wA[o++] = p[3 * s.b + 2];
        }
      }
      this.pose(i, f.id, f.species, p);
      this.slotById.set(f.id, i);
      i++;
    }
    const drawn = i;
    this.count = drawn;
    // Shadows of a crowd cost a second pass over every vertex for little to see.
    this.mesh.castShadow = drawn <= 300;
    this.poses.length = drawn;
    this.keys.length = Math.max(this.keys.length, drawn);
    this.geometry.setDrawRange(0, 3 * TRIS_PER_FISH * drawn);
    pos.needsUpdate = true;
    nrm.needsUpdate = true;
    if (colorsChanged) col.needsUpdate = true;
    this.wireGeometry.setDrawRange(0, 2 * SPRINGS.length * drawn);
    this.nodeGeometry.setDrawRange(0, FISH_NODES * drawn);
    if (showWire) {
      wpos.needsUpdate = true;
      npos.needsUpdate = true;
    }
  }

  private pose(i: number, id: number, species: number, p: Float32Array): void {
    let pose = this.poses[i];
    if (!pose) {
      pose = { id, species, centre: new Vector3(), snout: new Vector3(), forward: new Vector3(), up: new Vector3() };
      this.poses[i] = pose;
    }
    pose.id = id;
    pose.species = species;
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
  }

  /** Recolors every fish at the next update (a new header may name other species). */
  resetColors(): void {
    this.keys = [];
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
    const s = this.slotById.get(id);
    return s === undefined ? null : this.poses[s];
  }

  allPoses(): readonly FishPose[] {
    return this.poses;
  }

  /** The fish under the ray, by id. */
  pick(raycaster: Raycaster): number | null {
    if (this.count === 0) return null;
    this.geometry.computeBoundingSphere();
    const hits = raycaster.intersectObject(this.mesh, false);
    for (const h of hits) {
      if (h.faceIndex === undefined || h.faceIndex === null) continue;
      const slot = Math.floor(h.faceIndex / TRIS_PER_FISH);
      if (slot < this.count) return this.poses[slot].id;
    }
    return null;
  }
}
