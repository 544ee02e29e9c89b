// The shoal.v1 wire protocol of `shoal view`: binary messages whose first byte is the type
// (1 header JSON, 2 frame payload, 3 status JSON, 4 inspect JSON), text messages holding
// `{"error": …}`, and the JSON commands the page sends back. Frame payloads are exactly the
// frames of a `.shoal` recording; their byte layout is in docs/recording.md, frame.ts decodes
// them (re-exported here), and test/protocol.test.ts checks the decoders against payloads
// encoded by the Rust codec.
//
// Every decoding function throws a ProtocolError (never anything else) on malformed input,
// naming the field and the byte offset; the page catches it and shows it in its banner.

import { decodeFrame, ProtocolError, type Frame } from "./frame";

export {
  COURTSHIP_STAGES,
  decodeFrame,
  FISH_NODES,
  ProtocolError,
  type Event,
  type FishFrame,
  type FoodFrame,
  type Frame,
  type HookFrame,
  type PlantFrame,
} from "./frame";

export const PROTOCOL = "shoal.v1";

export const MSG_HEADER = 1;
export const MSG_FRAME = 2;
export const MSG_STATUS = 3;
export const MSG_INSPECT = 4;

// ---------------------------------------------------------------------------------------
// Header

export interface SpeciesAppearance {
  name: string;
  kind: string;
  body_length: number;
  /** sRGB bytes: body, belly, fin (as many as the writer gave). */
  colors: [number, number, number][];
  pattern: string;
}

export interface CodeNames {
  intentions: string[];
  behaviors: string[];
  motors: string[];
}

export interface Header {
  scene: string;
  scene_format: string;
  software: string;
  species: SpeciesAppearance[];
  dt: number;
  seed: number;
  fish_count: number;
  has_plants: boolean;
  has_food: boolean;
  has_hook: boolean;
  codes: CodeNames;
}

type Json = Record<string, unknown>;

function parseJsonObject(text: string, what: string): Json {
  let v: unknown;
  try {
    v = JSON.parse(text);
  } catch (e) {
    throw new ProtocolError(`${what}: not valid JSON (${(e as Error).message})`);
  }
  if (typeof v !== "object" || v === null || Array.isArray(v)) {
    throw new ProtocolError(`${what}: expected a JSON object`);
  }
  return v as Json;
}

function field<T>(o: Json, key: string, what: string, check: (v: unknown) => v is T, expected: string, dflt?: T): T {
  const v = o[key];
  if (v === undefined && dflt !== undefined) return dflt;
  if (!check(v)) throw new ProtocolError(`${what}: \`${key}\` should be ${expected}, found ${JSON.stringify(v) ?? "nothing"}`);
  return v;
}

const isString = (v: unknown): v is string => typeof v === "string";
const isNumber = (v: unknown): v is number => typeof v === "number" && Number.isFinite(v);
const isBool = (v: unknown): v is boolean => typeof v === "boolean";
const isStringArray = (v: unknown): v is string[] => Array.isArray(v) && v.every(isString);
const isByte = (v: unknown): v is number => Number.isInteger(v) && (v as number) >= 0 && (v as number) <= 255;
const isRgb = (v: unknown): v is [number, number, number] => Array.isArray(v) && v.length === 3 && v.every(isByte);

/** The header JSON (the recording's `Header`). */
export function parseHeader(text: string): Header {
  const o = parseJsonObject(text, "header");
  const speciesRaw = field(o, "species", "header", Array.isArray, "an array");
  const species = speciesRaw.map((s, i): SpeciesAppearance => {
    const what = `header species[${i}]`;
    if (typeof s !== "object" || s === null) throw new ProtocolError(`${what}: expected an object`);
    const so = s as Json;
    const colors = field(so, "colors", what, Array.isArray, "an array of [r, g, b] bytes");
    if (!colors.every(isRgb)) throw new ProtocolError(`${what}: \`colors\` should be an array of [r, g, b] bytes`);
    return {
      name: field(so, "name", what, isString, "a string"),
      kind: field(so, "kind", what, isString, "a string", ""),
      body_length: field(so, "body_length", what, isNumber, "a finite number"),
      colors: colors as [number, number, number][],
      pattern: field(so, "pattern", what, isString, "a string", "plain"),
    };
  });
  const codesRaw = o.codes === undefined ? {} : o.codes;
  if (typeof codesRaw !== "object" || codesRaw === null) throw new ProtocolError("header: `codes` should be an object");
  const co = codesRaw as Json;
  return {
    scene: field(o, "scene", "header", isString, "a string"),
    scene_format: field(o, "scene_format", "header", isString, "a string", ""),
    software: field(o, "software", "header", isString, "a string", ""),
    species,
    dt: field(o, "dt", "header", isNumber, "a finite number"),
    seed: field(o, "seed", "header", isNumber, "an integer"),
    fish_count: field(o, "fish_count", "header", isNumber, "an integer"),
    has_plants: field(o, "has_plants", "header", isBool, "a boolean", false),
    has_food: field(o, "has_food", "header", isBool, "a boolean", false),
    has_hook: field(o, "has_hook", "header", isBool, "a boolean", false),
    codes: {
      intentions: field(co, "intentions", "header codes", isStringArray, "an array of strings", []),
      behaviors: field(co, "behaviors", "header codes", isStringArray, "an array of strings", []),
      motors: field(co, "motors", "header codes", isStringArray, "an array of strings", []),
    },
  };
}

// ---------------------------------------------------------------------------------------
// Status and inspect

export interface Status {
  steps_per_s: number;
  paused: boolean;
  speed: number;
  /** Replay: the current frame index. */
  frame: number;
  /** Replay: frames in the recording (0 live). */
  frames: number;
  mode: "live" | "replay";
  /** Simulated time, seconds (null if the server does not say). */
  time: number | null;
  /** Fishes alive (null if the server does not say). */
  fish: number | null;
}

const optNumber = (o: Json, key: string, dflt: number): number => (isNumber(o[key]) ? (o[key] as number) : dflt);
const optNumberOrNull = (o: Json, key: string): number | null => (isNumber(o[key]) ? (o[key] as number) : null);

/** The status JSON. Fields a server does not send get defaults, so older servers work. */
export function parseStatus(text: string): Status {
  const o = parseJsonObject(text, "status");
  const frames = optNumber(o, "frames", 0);
  const mode = o.mode === "replay" || o.mode === "live" ? o.mode : frames > 0 ? "replay" : "live";
  return {
    steps_per_s: optNumber(o, "steps_per_s", 0),
    paused: o.paused === true,
    speed: optNumber(o, "speed", 1),
    frame: optNumber(o, "frame", 0),
    frames,
    mode,
    time: optNumberOrNull(o, "time"),
    fish: optNumberOrNull(o, "fish"),
  };
}

export type LikesLight = "bright" | "dark" | "none";
export type LikesTemperature = "warm" | "cold" | "none";

export interface Habits {
  likes_light: LikesLight;
  likes_temperature: LikesTemperature;
  schools: boolean;
  /** Switch targets only when another is this much closer, body lengths. */
  persistence: number;
  /** Digestion rate p0, per step. */
  p0: number;
  /** Half extents of the collision sensitivity box: forward, sideways, vertical, body lengths. */
  sensitivity_box: [number, number, number];
}

/** A fish's life, in a world with life (`docs/life.md`). */
export interface Life {
  serial: number;
  generation: number;
  /** The mother's and the father's serials; null for a founder. */
  parents: [number, number] | null;
  age_s: number;
  /** "adult", or "larva, stage k of n". */
  stage: string;
  /** The continuous genes by name, in the server's order. */
  genes: [string, number][];
  color: [number, number, number] | null;
  pattern: string | null;
}

export interface Inspect {
  fish: number;
  species: string | null;
  male: boolean | null;
  intention: string | null;
  behavior: string | null;
  motor: string | null;
  hunger: number | null;
  libido: number | null;
  fear: number | null;
  target: [number, number, number] | null;
  target_kind: "food" | "fish" | null;
  habits: Habits | null;
  view: { range: number; angle_deg: number } | null;
  body_length: number | null;
  life: Life | null;
}

const isPoint = (v: unknown): v is [number, number, number] => Array.isArray(v) && v.length === 3 && v.every(isNumber);
const optString = (o: Json, key: string): string | null => (isString(o[key]) ? (o[key] as string) : null);

function parseHabits(v: unknown): Habits | null {
  if (typeof v !== "object" || v === null) return null;
  const h = v as Json;
  const light = h.likes_light;
  const temp = h.likes_temperature;
  return {
    likes_light: light === "bright" || light === "dark" ? light : "none",
    likes_temperature: temp === "warm" || temp === "cold" ? temp : "none",
    schools: h.schools === true,
    persistence: optNumber(h, "persistence", 0),
    p0: optNumber(h, "p0", 0),
    sensitivity_box: isPoint(h.sensitivity_box) ? h.sensitivity_box : [1, 0.5, 0.4],
  };
}

const isCount = (v: unknown): v is number => Number.isInteger(v) && (v as number) >= 0;

function parseLife(v: unknown): Life | null {
  if (typeof v !== "object" || v === null) return null;
  const l = v as Json;
  if (!isCount(l.serial) || !isCount(l.generation)) return null;
  const parents = Array.isArray(l.parents) && l.parents.length === 2 && l.parents.every(isCount) ? (l.parents as [number, number]) : null;
  const genes = typeof l.genes === "object" && l.genes !== null ? Object.entries(l.genes as Json).filter((e): e is [string, number] => isNumber(e[1])) : [];
  return {
    serial: l.serial,
    generation: l.generation,
    parents,
    age_s: optNumber(l, "age_s", 0),
    stage: optString(l, "stage") ?? "adult",
    genes,
    color: isRgb(l.color) ? l.color : null,
    pattern: optString(l, "pattern"),
  };
}

/** An inspect message: one fish's mind, for the inspector. Only `fish` is required. */
export function parseInspect(text: string): Inspect {
  const o = parseJsonObject(text, "inspect");
  const fish = field(o, "fish", "inspect", (v): v is number => Number.isInteger(v) && (v as number) >= 0, "a fish id");
  const view = typeof o.view === "object" && o.view !== null ? (o.view as Json) : null;
  const kind = o.target_kind;
  return {
    fish,
    species: optString(o, "species"),
    male: isBool(o.male) ? o.male : null,
    intention: optString(o, "intention"),
    behavior: optString(o, "behavior"),
    motor: optString(o, "motor"),
    hunger: optNumberOrNull(o, "hunger"),
    libido: optNumberOrNull(o, "libido"),
    fear: optNumberOrNull(o, "fear"),
    target: isPoint(o.target) ? o.target : null,
    target_kind: kind === "food" || kind === "fish" ? kind : null,
    habits: parseHabits(o.habits),
    view: view && isNumber(view.range) ? { range: view.range, angle_deg: optNumber(view, "angle_deg", 300) } : null,
    body_length: optNumberOrNull(o, "body_length"),
    life: parseLife(o.life),
  };
}

// ---------------------------------------------------------------------------------------
// Messages

export type Message =
  | { type: "header"; header: Header }
  | { type: "frame"; frame: Frame; bytes: number }
  | { type: "status"; status: Status }
  | { type: "inspect"; inspect: Inspect }
  | { type: "error"; message: string }
  | { type: "unknown"; code: number };

const utf8 = new TextDecoder("utf-8", { fatal: true });

function text(body: Uint8Array, what: string): string {
  try {
    return utf8.decode(body);
  } catch {
    throw new ProtocolError(`${what}: not UTF-8`);
  }
}

/** One WebSocket message: binary (ArrayBuffer or bytes) by its type byte, or text. */
export function decodeMessage(data: ArrayBuffer | Uint8Array | string): Message {
  if (typeof data === "string") {
    let v: unknown;
    try {
      v = JSON.parse(data);
    } catch {
      throw new ProtocolError(`unexpected text message from the server: ${data.slice(0, 200)}`);
    }
    if (typeof v === "object" && v !== null && typeof (v as Json).error === "string") {
      return { type: "error", message: (v as Json).error as string };
    }
    throw new ProtocolError(`unexpected text message from the server: ${data.slice(0, 200)}`);
  }
  const b = data instanceof Uint8Array ? data : new Uint8Array(data);
  if (b.length === 0) throw new ProtocolError("empty message from the server");
  const body = b.subarray(1);
  switch (b[0]) {
    case MSG_HEADER:
      return { type: "header", header: parseHeader(text(body, "header")) };
    case MSG_FRAME:
      return { type: "frame", frame: decodeFrame(body), bytes: body.length };
    case MSG_STATUS:
      return { type: "status", status: parseStatus(text(body, "status")) };
    case MSG_INSPECT:
      return { type: "inspect", inspect: parseInspect(text(body, "inspect")) };
    default:
      // A later server may add message types; the page ignores those it does not know.
      return { type: "unknown", code: b[0] };
  }
}

// ---------------------------------------------------------------------------------------
// Commands

export type Command =
  | { cmd: "pause" }
  | { cmd: "play" }
  | { cmd: "step" }
  | { cmd: "speed"; value: number }
  | { cmd: "seek"; frame: number }
  | { cmd: "inspect"; fish: number | null }
  | { cmd: "habits"; fish: number; habits: Partial<Habits> };

export function encodeCommand(c: Command): string {
  return JSON.stringify(c);
}
