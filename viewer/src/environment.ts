// The world around the fishes: water (tint, fog, light from above), the seabed and rocks
// from the scene, and the moving parts of each frame: plants, food and the hook.

import {
  BackSide,
  BoxGeometry,
  BufferAttribute,
  BufferGeometry,
  CapsuleGeometry,
  Color,
  DirectionalLight,
  DoubleSide,
  DynamicDrawUsage,
  EdgesGeometry,
  Fog,
  Group,
  HemisphereLight,
  IcosahedronGeometry,
  InstancedMesh,
  Line,
  LineBasicMaterial,
  LineSegments,
  Matrix4,
  Mesh,
  MeshBasicMaterial,
  MeshStandardMaterial,
  PlaneGeometry,
  Quaternion,
  Scene,
  SphereGeometry,
  SRGBColorSpace,
  TorusGeometry,
  Vector3,
} from "three";
import { toThree, toThreeArray } from "./coords";
import type { Frame } from "./protocol";
import type { Rock, SceneInfo } from "./scene";

export const WATER_COLOR = new Color().setHex(0x0f4f66, SRGBColorSpace);

/**
 * The water all around, far off: brighter towards the surface, darker below, the fog's
 * color at the horizon so that distant things fade into it.
 */
function waterDome(): Mesh {
  const g = new SphereGeometry(1, 32, 16);
  const p = g.getAttribute("position") as BufferAttribute;
  const colors = new Float32Array(3 * p.count);
  const up = new Color().setHex(0x5fb4c8, SRGBColorSpace);
  const down = new Color().setHex(0x04202c, SRGBColorSpace);
  const c = new Color();
  for (let k = 0; k < p.count; k++) {
    const y = p.getY(k);
    if (y >= 0) c.copy(WATER_COLOR).lerp(up, y ** 1.5);
    else c.copy(WATER_COLOR).lerp(down, (-y) ** 0.8);
    colors.set([c.r, c.g, c.b], 3 * k);
  }
  g.setAttribute("color", new BufferAttribute(colors, 3));
  const m = new Mesh(g, new MeshBasicMaterial({ vertexColors: true, side: BackSide, fog: false, depthWrite: false }));
  m.name = "water-dome";
  m.renderOrder = -1;
  m.frustumCulled = false;
  return m;
}

/** Lights, fog and background: clear blue-green water lit from the surface. */
export function setupWater(scene: Scene, info: SceneInfo): DirectionalLight {
  scene.background = WATER_COLOR.clone();
  const old = scene.getObjectByName("water-dome");
  if (old) scene.remove(old);
  const dome = waterDome();
  // Centred on the tank, beyond everything else but inside the camera's far plane.
  const [dx, dy, dz] = info.size;
  dome.position.copy(toThree(dx / 2, dy / 2, dz / 2));
  dome.scale.setScalar(4 * Math.max(dx, dy, dz) + 50);
  scene.add(dome);
  scene.fog = new Fog(WATER_COLOR.clone(), 1, 2 * info.visibility);
  scene.add(new HemisphereLight(new Color().setHex(0xbfe8ff, SRGBColorSpace), new Color().setHex(0x5a7a6a, SRGBColorSpace), 2.0));
  const sun = new DirectionalLight(new Color().setHex(0xfff1d0, SRGBColorSpace), 2.2);
  const [sx, sy, sz] = info.size;
  sun.position.copy(toThree(sx * 0.45, sy * 0.4, sz + 8));
  sun.target.position.copy(toThree(sx / 2, sy / 2, 0));
  sun.castShadow = true;
  sun.shadow.mapSize.set(1024, 1024);
  const half = Math.max(sx, sy) * 0.75;
  Object.assign(sun.shadow.camera, { left: -half, right: half, top: half, bottom: -half, near: 1, far: sz + 20 });
  sun.shadow.bias = -0.0005;
  scene.add(sun, sun.target);
  return sun;
}

/** Fog that leaves the looked-at water clear and fades what lies `visibility` beyond it. */
export function updateFog(scene: Scene, cameraToTarget: number, visibility: number): void {
  const fog = scene.fog as Fog | null;
  if (!fog) return;
  fog.near = Math.max(0.1, cameraToTarget * 0.7);
  fog.far = fog.near + 2 * visibility;
}

/** A deterministic value in [−1, 1] for a point, for rock bumps. */
function bump(x: number, y: number, z: number, seed: number): number {
  const h = Math.sin(x * 12.9898 + y * 78.233 + z * 37.719 + seed * 19.17) * 43758.5453;
  return 2 * (h - Math.floor(h)) - 1;
}

function rockMesh(r: Rock, i: number, material: MeshStandardMaterial): Mesh {
  if (r.shape === "sphere") {
    const g = new IcosahedronGeometry(r.radius, 3);
    const p = g.getAttribute("position") as BufferAttribute;
    const v = new Vector3();
    for (let k = 0; k < p.count; k++) {
      v.fromBufferAttribute(p, k);
      // Vertices are duplicated per face: bump by position so the surface stays closed.
      const s = 1 + 0.07 * bump(Math.round(v.x * 1e4), Math.round(v.y * 1e4), Math.round(v.z * 1e4), i);
      p.setXYZ(k, v.x * s, v.y * s, v.z * s);
    }
    g.computeVertexNormals();
    const m = new Mesh(g, material);
    m.position.copy(toThree(...r.center));
    return m;
  }
  if (r.shape === "capsule") {
    const a = toThree(...r.a);
    const b = toThree(...r.b);
    const len = a.distanceTo(b);
    const m = new Mesh(new CapsuleGeometry(r.radius, len, 6, 16), material);
    m.position.copy(a).add(b).multiplyScalar(0.5);
    if (len > 0) m.quaternion.setFromUnitVectors(new Vector3(0, 1, 0), b.clone().sub(a).normalize());
    return m;
  }
  const [hx, hy, hz] = r.half_extents;
  // Box axes in three.js: x, up (simulation z), −(simulation y); yaw about the vertical is
  // the same angle about three's y (coords.ts).
  const m = new Mesh(new BoxGeometry(2 * hx, 2 * hz, 2 * hy), material);
  m.position.copy(toThree(...r.center));
  m.rotation.y = (r.yaw_deg * Math.PI) / 180;
  return m;
}

/** Time and light of the caustics: the surface's moving light pattern on the seabed and rocks. */
export const caustics = { time: { value: 0 }, surface: { value: 3 }, attenuation: { value: 0.08 } };

/**
 * Adds caustics to a standard material: bright moving lines where the waves focus the
 * light, fading with depth as the light does (`world.light.attenuation`).
 */
function withCaustics(m: MeshStandardMaterial): MeshStandardMaterial {
  m.onBeforeCompile = (shader) => {
    shader.uniforms.uCausticTime = caustics.time;
    shader.uniforms.uSurface = caustics.surface;
    shader.uniforms.uAttenuation = caustics.attenuation;
    shader.vertexShader = shader.vertexShader
      .replace("#include <common>", "#include <common>\nvarying vec3 vCausticPos;")
      .replace("#include <begin_vertex>", "#include <begin_vertex>\nvCausticPos = (modelMatrix * vec4(transformed, 1.0)).xyz;");
    shader.fragmentShader = shader.fragmentShader
      .replace(
        "#include <common>",
        `#include <common>
varying vec3 vCausticPos;
uniform float uCausticTime;
uniform float uSurface;
uniform float uAttenuation;
float causticAt(vec2 p, float t) {
  vec2 q = p * 2.5;
  float c = sin(q.x * 1.7 + t * 0.9 + sin(q.y * 1.3 + t * 0.7))
          + sin(q.y * 1.9 - t * 0.8 + sin(q.x * 1.1 - t * 0.6))
          + sin((q.x + q.y) * 1.3 + t * 1.1);
  return pow(1.0 - abs(c) / 3.0, 8.0);
}`,
      )
      .replace(
        "#include <emissivemap_fragment>",
        `#include <emissivemap_fragment>
float causticDepth = max(uSurface - vCausticPos.y, 0.0);
// Lit from above only: faces turned down get none (normal is in view space).
float causticUp = clamp(dot(normal, (viewMatrix * vec4(0.0, 1.0, 0.0, 0.0)).xyz), 0.0, 1.0);
totalEmissiveRadiance += diffuseColor.rgb * 0.6 * causticAt(vCausticPos.xz, uCausticTime) * exp(-uAttenuation * causticDepth) * causticUp;`,
      );
  };
  return m;
}

/** The water box's static parts: seabed, rocks, surface and the tank's edges. */
export function buildStatic(info: SceneInfo, seabedHeight: (x: number, y: number) => number): Group {
  const g = new Group();
  g.name = "static";
  const [sx, sy, sz] = info.size;

  const rows = info.seabed.length >= 2 ? info.seabed.length : 2;
  const cols = info.seabed.length >= 2 ? info.seabed[0].length : 2;
  // Enough segments to follow the height field, and some for a flat seabed's lighting.
  const segX = Math.max(cols - 1, 16);
  const segY = Math.max(rows - 1, 16);
  const bed = new PlaneGeometry(sx, sy, segX, segY);
  // PlaneGeometry lies in x–y; rotate to the seabed (three's x–z), then place heights.
  bed.rotateX(-Math.PI / 2);
  bed.translate(sx / 2, 0, -sy / 2);
  const bp = bed.getAttribute("position") as BufferAttribute;
  const colors = new Float32Array(3 * bp.count);
  const sand = new Color().setHex(0xc9b48a, SRGBColorSpace);
  const dark = new Color().setHex(0x8a7a5c, SRGBColorSpace);
  const c = new Color();
  for (let k = 0; k < bp.count; k++) {
    const x = bp.getX(k);
    const y = -bp.getZ(k);
    bp.setY(k, seabedHeight(x, y));
    c.copy(sand).lerp(dark, 0.5 + 0.5 * bump(Math.round(x * 40), Math.round(y * 40), 0, 3));
    colors.set([c.r, c.g, c.b], 3 * k);
  }
  bed.setAttribute("color", new BufferAttribute(colors, 3));
  bed.computeVertexNormals();
  caustics.surface.value = sz;
  caustics.attenuation.value = info.lightAttenuation;
  const seabed = new Mesh(bed, withCaustics(new MeshStandardMaterial({ vertexColors: true, roughness: 1 })));
  seabed.receiveShadow = true;
  seabed.name = "seabed";
  g.add(seabed);

  const rockMat = withCaustics(new MeshStandardMaterial({ color: new Color().setHex(0x8a8174, SRGBColorSpace), roughness: 0.95, flatShading: true }));
  info.rocks.forEach((r, i) => {
    const m = rockMesh(r, i, rockMat);
    m.castShadow = true;
    m.receiveShadow = true;
    m.name = `rock-${i}`;
    g.add(m);
  });

  const surface = new Mesh(
    new PlaneGeometry(sx, sy),
    new MeshBasicMaterial({ color: new Color().setHex(0x8fd6e8, SRGBColorSpace), transparent: true, opacity: 0.18, side: DoubleSide, depthWrite: false }),
  );
  surface.rotation.x = -Math.PI / 2;
  surface.position.copy(toThree(sx / 2, sy / 2, sz));
  surface.name = "surface";
  g.add(surface);

  const edges = new LineSegments(
    new EdgesGeometry(new BoxGeometry(sx, sz, sy)),
    new LineBasicMaterial({ color: new Color().setHex(0x9ad0e0, SRGBColorSpace), transparent: true, opacity: 0.25 }),
  );
  edges.position.copy(toThree(sx / 2, sy / 2, sz / 2));
  g.add(edges);
  return g;
}

/** Stations along each plant blade: the node chain, interpolated. */
const PLANT_SUB = 3;

/** Plants as swaying ribbons through their node chains (each chain one blade). */
export class Plants {
  readonly mesh: Mesh;
  private readonly geometry = new BufferGeometry();
  private capacity = 0;

  constructor() {
    this.mesh = new Mesh(
      this.geometry,
      new MeshStandardMaterial({ vertexColors: true, side: DoubleSide, roughness: 0.8 }),
    );
    this.mesh.frustumCulled = false;
    this.mesh.castShadow = true;
    this.mesh.name = "plants";
    this.ensure(1);
  }

  private ensure(verts: number): void {
    if (verts <= this.capacity) return;
    const cap = Math.max(verts, 2 * this.capacity, 256);
    const attr = (n: number) => new BufferAttribute(new Float32Array(n), 3).setUsage(DynamicDrawUsage);
    this.geometry.dispose();
    this.geometry.setAttribute("position", attr(3 * cap));
    this.geometry.setAttribute("normal", attr(3 * cap));
    this.geometry.setAttribute("color", attr(3 * cap));
    this.geometry.setIndex(new BufferAttribute(new Uint32Array(3 * cap), 1).setUsage(DynamicDrawUsage));
    this.capacity = cap;
  }

  update(frame: Frame): void {
    let verts = 0;
    for (const p of frame.plants) {
      const n = p.nodes.length / 3;
      if (n >= 2) verts += 2 * ((n - 1) * PLANT_SUB + 1);
    }
    this.ensure(verts);
    const pos = this.geometry.getAttribute("position") as BufferAttribute;
    const nrm = this.geometry.getAttribute("normal") as BufferAttribute;
    const col = this.geometry.getAttribute("color") as BufferAttribute;
    const idx = this.geometry.getIndex() as BufferAttribute;
    const P = pos.array as Float32Array;
    const N = nrm.array as Float32Array;
    const C = col.array as Float32Array;
    const I = idx.array as Uint32Array;
    let v = 0;
    let k = 0;
    const q = new Float32Array(3);
    const pts: Vector3[] = [];
    const base = new Color().setHex(0x3f8a35, SRGBColorSpace);
    const tip = new Color().setHex(0xa8d860, SRGBColorSpace);
    const c = new Color();
    for (const plant of frame.plants) {
      const n = plant.nodes.length / 3;
      if (n < 2) continue;
      pts.length = 0;
      let finite = true;
      for (let i = 0; i < n; i++) {
        toThreeArray(q, 0, plant.nodes[3 * i], plant.nodes[3 * i + 1], plant.nodes[3 * i + 2]);
        finite &&= Number.isFinite(q[0] + q[1] + q[2]);
        pts.push(new Vector3(q[0], q[1], q[2]));
      }
      if (!finite) continue;
      let len = 0;
      for (let i = 1; i < n; i++) len += pts[i].distanceTo(pts[i - 1]);
      // Each blade faces its own way, about the vertical.
      const az = plant.id * 2.399963;
      const side0 = new Vector3(Math.cos(az), 0, Math.sin(az));
      const stations = (n - 1) * PLANT_SUB + 1;
      const first = v;
      for (let s = 0; s < stations; s++) {
        const u = s / PLANT_SUB;
        const i = Math.min(Math.floor(u), n - 2);
        const t = u - i;
        // Catmull–Rom through the chain, ends extrapolated.
        const p0 = i > 0 ? pts[i - 1] : pts[0].clone().multiplyScalar(2).sub(pts[1]);
        const p1 = pts[i];
        const p2 = pts[i + 1];
        const p3 = i + 2 < n ? pts[i + 2] : pts[n - 1].clone().multiplyScalar(2).sub(pts[n - 2]);
        const t2 = t * t;
        const t3 = t2 * t;
        const w = [(-t3 + 2 * t2 - t) / 2, (3 * t3 - 5 * t2 + 2) / 2, (-3 * t3 + 4 * t2 + t) / 2, (t3 - t2) / 2];
        const x = new Vector3().addScaledVector(p0, w[0]).addScaledVector(p1, w[1]).addScaledVector(p2, w[2]).addScaledVector(p3, w[3]);
        const tan = p2.clone().sub(p1).normalize();
        const side = side0.clone().addScaledVector(tan, -side0.dot(tan)).normalize();
        const f = s / (stations - 1);
        // A blade: widest a third of the way up, pointed at the tip.
        const width = Math.max(0.015, 0.12 * len) * Math.sin(Math.PI * Math.min(1, 0.15 + f)) * (1 - 0.85 * f);
        const normal = new Vector3().crossVectors(tan, side).normalize();
        c.copy(base).lerp(tip, f);
        for (const sgn of [-0.5, 0.5]) {
          P[3 * v] = x.x + sgn * width * side.x;
          P[3 * v + 1] = x.y + sgn * width * side.y;
          P[3 * v + 2] = x.z + sgn * width * side.z;
          N[3 * v] = normal.x;
          N[3 * v + 1] = normal.y;
          N[3 * v + 2] = normal.z;
          C[3 * v] = c.r;
          C[3 * v + 1] = c.g;
          C[3 * v + 2] = c.b;
          v++;
        }
      }
      for (let s = 0; s < stations - 1; s++) {
        const a = first + 2 * s;
        I[k++] = a;
        I[k++] = a + 1;
        I[k++] = a + 2;
        I[k++] = a + 1;
        I[k++] = a + 3;
        I[k++] = a + 2;
      }
    }
    this.geometry.setDrawRange(0, k);
    pos.needsUpdate = true;
    nrm.needsUpdate = true;
    col.needsUpdate = true;
    idx.needsUpdate = true;
  }
}

/** Food particles as small instanced spheres. */
export class FoodParticles {
  mesh: InstancedMesh;
  private readonly geometry = new SphereGeometry(0.012, 8, 6);
  private readonly material = new MeshStandardMaterial({ color: new Color().setHex(0xe0c060, SRGBColorSpace), roughness: 0.6, emissive: new Color().setHex(0x302000, SRGBColorSpace) });
  private readonly m = new Matrix4();

  constructor(private readonly parent: Group) {
    this.mesh = this.make(64);
  }

  private make(n: number): InstancedMesh {
    const m = new InstancedMesh(this.geometry, this.material, n);
    m.frustumCulled = false;
    m.count = 0;
    m.name = "food";
    this.parent.add(m);
    return m;
  }

  update(frame: Frame): void {
    const n = frame.food.length;
    if (n > this.mesh.instanceMatrix.count) {
      this.parent.remove(this.mesh);
      this.mesh.dispose();
      this.mesh = this.make(Math.max(n, 2 * this.mesh.instanceMatrix.count));
    }
    const v = new Vector3();
    for (let i = 0; i < n; i++) {
      const [x, y, z] = frame.food[i].pos;
      this.m.makeTranslation(toThree(x, y, z, v));
      this.mesh.setMatrixAt(i, this.m);
    }
    this.mesh.count = n;
    this.mesh.instanceMatrix.needsUpdate = true;
  }
}

/** The fishing line from the surface and the hook with its bait. */
export class Hook {
  readonly group = new Group();
  private readonly line: Line;
  private readonly hook: Group;
  private readonly bait: Mesh;

  constructor() {
    this.group.name = "hook";
    const lg = new BufferGeometry();
    lg.setAttribute("position", new BufferAttribute(new Float32Array(6), 3).setUsage(DynamicDrawUsage));
    this.line = new Line(lg, new LineBasicMaterial({ color: 0xe8f0f0, transparent: true, opacity: 0.8 }));
    this.line.frustumCulled = false;
    this.hook = new Group();
    const metal = new MeshStandardMaterial({ color: 0xb0b8c0, metalness: 0.9, roughness: 0.3 });
    const bend = new Mesh(new TorusGeometry(0.02, 0.003, 6, 16, Math.PI * 1.3), metal);
    bend.rotation.z = Math.PI;
    const shank = new Mesh(new BoxGeometry(0.005, 0.05, 0.005), metal);
    shank.position.set(0.02, 0.025, 0);
    this.bait = new Mesh(new SphereGeometry(0.014, 10, 8), new MeshStandardMaterial({ color: 0xd05050, roughness: 0.7 }));
    this.bait.position.set(-0.02, 0, 0);
    this.hook.add(bend, shank, this.bait);
    this.group.add(this.line, this.hook);
    this.group.visible = false;
  }

  update(frame: Frame): void {
    const h = frame.hook;
    this.group.visible = h !== null;
    if (!h) return;
    const a = this.line.geometry.getAttribute("position") as BufferAttribute;
    toThreeArray(a.array as Float32Array, 0, ...h.line_top);
    toThreeArray(a.array as Float32Array, 3, ...h.hook);
    a.needsUpdate = true;
    this.hook.position.copy(toThree(...h.hook));
    // The bait is gone once a fish has taken it.
    this.bait.visible = h.hooked_fish === null;
  }
}

/** A rotation taking three's +x, +y, +z to `forward`, `up` and their cross product. */
export function basis(forward: Vector3, up: Vector3): Quaternion {
  const side = new Vector3().crossVectors(forward, up).normalize();
  const m = new Matrix4().makeBasis(forward, up, side);
  return new Quaternion().setFromRotationMatrix(m);
}
