// The scene's scripted camera (docs/scenes.md, `[camera]`): the `[[camera.script]]`
// keyframes of the header's resolved scene and the view they give at a simulated time.
// Everything here is in simulation coordinates (metres, z up); the page converts with
// `toThree` (coords.ts).

import { parse } from "smol-toml";
import type { Vec3 } from "./scene";

/** One keyframe: at `time` (s) the eye is at `position` looking at `look_at`. */
export interface CameraKey {
  time: number;
  position: Vec3;
  look_at: Vec3;
  /** Vertical field of view, degrees (50 when the scene leaves it out). */
  fov_deg: number;
}

/** Keyframes in increasing time, at least one. */
export type CameraScript = CameraKey[];

export interface CameraView {
  position: Vec3;
  lookAt: Vec3;
  fov: number;
}

export const DEFAULT_FOV_DEG = 50;

const num = (v: unknown): v is number => typeof v === "number" && Number.isFinite(v);
const vec3 = (v: unknown): v is Vec3 => Array.isArray(v) && v.length === 3 && v.every(num);
const isTable = (v: unknown): v is Record<string, unknown> => typeof v === "object" && v !== null && !Array.isArray(v);

/**
 * The script from the parsed scene's `camera` table, or null when there is none. The server
 * sends validated scenes, so a malformed one is not expected; should it come, the script is
 * dropped as a whole (null) rather than played with holes: a keyframe without a finite time,
 * position or look_at, or times that do not increase.
 */
export function cameraScriptFrom(camera: unknown): CameraScript | null {
  if (!isTable(camera) || !Array.isArray(camera.script) || camera.script.length === 0) return null;
  const keys: CameraKey[] = [];
  for (const k of camera.script) {
    if (!isTable(k) || !num(k.time) || !vec3(k.position) || !vec3(k.look_at)) return null;
    if (k.fov_deg !== undefined && !num(k.fov_deg)) return null;
    if (keys.length > 0 && !(k.time > keys[keys.length - 1].time)) return null;
    keys.push({
      time: k.time,
      position: [...k.position],
      look_at: [...k.look_at],
      fov_deg: num(k.fov_deg) ? k.fov_deg : DEFAULT_FOV_DEG,
    });
  }
  return keys;
}

/** The script of a scene's TOML text; null when it has none or cannot be read. Never throws. */
export function readCameraScript(text: string): CameraScript | null {
  try {
    const doc = parse(text) as Record<string, unknown>;
    return cameraScriptFrom(doc.camera);
  } catch {
    return null;
  }
}

/**
 * The view at simulated time `t`: the first keyframe's before it, the last one's after it,
 * and in between the two keyframes around `t` blended by smoothstep of the fraction of the
 * segment elapsed, s = 3u² − 2u³ (u = (t − t₀) / (t₁ − t₀)), for position, look_at and fov
 * alike. Smoothstep rather than linear: the camera eases out of and into every keyframe, so
 * it never jerks into motion at the start of a shot or stops dead at its end, and its path
 * is still the straight segment between the keyframes' eyes (and between their looked-at
 * points). The price is that it slows down at intermediate keyframes too.
 */
export function cameraAt(script: CameraScript, t: number): CameraView {
  const n = script.length;
  const first = script[0];
  const last = script[n - 1];
  if (!(t > first.time)) return view(first); // also a NaN time
  if (t >= last.time) return view(last);
  // The segment [keys[i], keys[i + 1]) holding t, by bisection (up to 10,000 keyframes).
  let lo = 0;
  let hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (script[mid].time <= t) lo = mid;
    else hi = mid;
  }
  const a = script[lo];
  const b = script[hi];
  const u = (t - a.time) / (b.time - a.time);
  const s = u * u * (3 - 2 * u);
  return {
    position: mix3(a.position, b.position, s),
    lookAt: mix3(a.look_at, b.look_at, s),
    fov: a.fov_deg + (b.fov_deg - a.fov_deg) * s,
  };
}

function view(k: CameraKey): CameraView {
  return { position: [...k.position], lookAt: [...k.look_at], fov: k.fov_deg };
}

function mix3(a: Vec3, b: Vec3, s: number): Vec3 {
  return [a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s, a[2] + (b[2] - a[2]) * s];
}
