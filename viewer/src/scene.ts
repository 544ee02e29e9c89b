// What the page draws from the header's `scene` string (the resolved scene TOML, see
// docs/scenes.md): the water box, the seabed, rocks, the light and the camera's first
// keyframe and script. Anything missing or unreadable falls back to defaults, so a page still shows
// the fishes when the scene cannot be read.

import { parse } from "smol-toml";
import { cameraScriptFrom, type CameraScript } from "./camera";

export type Vec3 = [number, number, number];

export type Rock =
  | { shape: "sphere"; center: Vec3; radius: number }
  | { shape: "capsule"; a: Vec3; b: Vec3; radius: number }
  | { shape: "box"; center: Vec3; half_extents: Vec3; yaw_deg: number };

export interface SceneInfo {
  name: string;
  /** Extent of the water box, metres (x, y, depth). */
  size: Vec3;
  /** Seabed heights: rows along y, columns along x (empty: flat at z = 0). */
  seabed: number[][];
  visibility: number;
  lightAttenuation: number;
  rocks: Rock[];
  camera: { position: Vec3; look_at: Vec3; fov_deg: number } | null;
  /** The scripted camera's keyframes (camera.ts), null when the scene has none. */
  cameraScript: CameraScript | null;
  /** Why the scene could not be read, if it could not. */
  error: string | null;
}

export const DEFAULT_SCENE: SceneInfo = {
  name: "",
  size: [10, 10, 6],
  seabed: [],
  visibility: 8,
  lightAttenuation: 0.08,
  rocks: [],
  camera: null,
  cameraScript: null,
  error: null,
};

type Table = Record<string, unknown>;

const num = (v: unknown): v is number => typeof v === "number" && Number.isFinite(v);
const vec3 = (v: unknown): v is Vec3 => Array.isArray(v) && v.length === 3 && v.every(num);
const table = (v: unknown): Table => (typeof v === "object" && v !== null && !Array.isArray(v) ? (v as Table) : {});
const list = (v: unknown): unknown[] => (Array.isArray(v) ? v : []);

function rock(v: unknown): Rock | null {
  const r = table(v);
  if (r.shape === "sphere" && vec3(r.center) && num(r.radius)) return { shape: "sphere", center: r.center, radius: r.radius };
  if (r.shape === "capsule" && vec3(r.a) && vec3(r.b) && num(r.radius)) return { shape: "capsule", a: r.a, b: r.b, radius: r.radius };
  if (r.shape === "box" && vec3(r.center) && vec3(r.half_extents)) {
    return { shape: "box", center: r.center, half_extents: r.half_extents, yaw_deg: num(r.yaw_deg) ? r.yaw_deg : 0 };
  }
  return null;
}

/** The scene's drawable parts from its TOML text (`format` other than "toml": defaults). */
export function readScene(text: string, format = "toml"): SceneInfo {
  if (format !== "toml" && format !== "") return { ...DEFAULT_SCENE, error: `scene format "${format}" is not read by this page` };
  let doc: Table;
  try {
    doc = parse(text) as Table;
  } catch (e) {
    return { ...DEFAULT_SCENE, error: `the scene could not be read: ${(e as Error).message}` };
  }
  const world = table(doc.world);
  const size = vec3(world.size) ? world.size : DEFAULT_SCENE.size;
  const heights = list(table(world.seabed).heights);
  const seabed = heights.every((row) => Array.isArray(row) && row.every(num)) ? (heights as number[][]) : [];
  const light = table(world.light);
  const keys = list(table(doc.camera).script).map(table);
  const k0 = keys[0];
  return {
    name: typeof doc.name === "string" ? doc.name : "",
    size,
    seabed: seabed.length >= 2 && seabed[0].length >= 2 ? seabed : [],
    visibility: num(world.visibility) ? world.visibility : DEFAULT_SCENE.visibility,
    lightAttenuation: num(light.attenuation) ? light.attenuation : DEFAULT_SCENE.lightAttenuation,
    rocks: list(doc.rock)
      .map(rock)
      .filter((r): r is Rock => r !== null),
    camera:
      k0 && vec3(k0.position) && vec3(k0.look_at)
        ? { position: k0.position, look_at: k0.look_at, fov_deg: num(k0.fov_deg) ? k0.fov_deg : 50 }
        : null,
    cameraScript: cameraScriptFrom(doc.camera),
    error: null,
  };
}

/** Seabed height at (x, y): bilinear in the height field (docs/scenes.md), 0 when flat. */
export function seabedHeight(s: SceneInfo, x: number, y: number): number {
  const h = s.seabed;
  if (h.length < 2) return 0;
  const rows = h.length;
  const cols = h[0].length;
  const fx = Math.min(Math.max((x / s.size[0]) * (cols - 1), 0), cols - 1);
  const fy = Math.min(Math.max((y / s.size[1]) * (rows - 1), 0), rows - 1);
  const i = Math.min(Math.floor(fx), cols - 2);
  const j = Math.min(Math.floor(fy), rows - 2);
  const tx = fx - i;
  const ty = fy - j;
  const a = h[j][i] * (1 - tx) + h[j][i + 1] * tx;
  const b = h[j + 1][i] * (1 - tx) + h[j + 1][i + 1] * tx;
  return a * (1 - ty) + b * ty;
}
