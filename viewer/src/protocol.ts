// The shoal.v1 wire protocol of `shoal view`: binary messages whose first byte is the type
// (1 header JSON, 2 frame payload, 3 status JSON, 4 inspect JSON), text messages holding
// `{"error": …}`, and the JSON commands the page sends back. Frame payloads are exactly the
// frames of a `.shoal` recording; their byte layout is in docs/recording.md, and
// test/protocol.test.ts checks this decoder against payloads encoded by the Rust codec.
//
// Every decoding function throws a ProtocolError (never anything else) on malformed input,
// naming the field and the byte offset; the page catches it and shows it in its banner.

export const PROTOCOL = "shoal.v1";

export const MSG_HEADER = 1;
export const MSG_FRAME = 2;
export const MSG_STATUS = 3;
export const MSG_INSPECT = 4;

/** Nodes of one fish body (node 0 the snout). */
export const FISH_NODES = 23;

const POSITION_BITS = 15;
const Q_MAX = (1 << (POSITION_BITS - 1)) - 1;
const Q_MASK = (1 << POSITION_BITS) - 1;
const STEP_EXPONENT_MIN = -48;
const STEP_EXPONENT_MAX = 48;
const ESCAPE = 0x80;
const FISH_ID_NEXT = 1;
const FISH_HAS_GENERATION = 2;
const FISH_HAS_SPECIES = 4;
const FISH_FLAGS_KNOWN = FISH_ID_NEXT | FISH_HAS_GENERATION | FISH_HAS_SPECIES;
const U32_MAX = 0xffff_ffff;

/** Bytes of a quantized block of n ≥ 1 nodes: base, step exponent, packed offsets. */
function blockLen(n: number): number {
  return 13 + Math.ceil(((n - 1) * 3 * POSITION_BITS) / 8);
}
const FISH_MIN_LEN = 1 + 6 + blockLen(FISH_NODES);

/** Malformed input: what is wrong, and where (byte offset in the payload, when known). */
export class ProtocolError extends Error {
  readonly at: number | undefined;
  constructor(message: string, at?: number) {
    super(at === undefined ? message : `${message} (at byte ${at})`);
    this.name = "ProtocolError";
    this.at = at;
  }
}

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
// Frames

export interface FishFrame {
  id: number;
  generation: number;
  species: number;
  intention: number;
  behavior: number;
  motor: number;
  /** Mental state in [0, 1], stored to 1/255 (byte / 255). */
  hunger: number;
  libido: number;
  fear: number;
  /** 23 nodes × (x, y, z), metres, simulation coordinates (z up), node 0 the snout. */
  nodes: Float32Array;
}

export interface PlantFrame {
  id: number;
  /** n nodes × (x, y, z), anchor first. */
  nodes: Float32Array;
}

export interface FoodFrame {
  id: number;
  pos: [number, number, number];
}

export interface HookFrame {
  line_top: [number, number, number];
  hook: [number, number, number];
  hooked_fish: number | null;
}

export type Event =
  | { tag: 1; type: "FoodEaten"; fish: number; food: number }
  | { tag: 2; type: "PreyEaten"; predator: number; prey: number }
  | { tag: 3; type: "Hooked"; fish: number }
  | { tag: 4; type: "IntentionChanged"; fish: number; from: number; to: number }
  | { tag: 5; type: "CourtshipStage"; fish: number; stage: number }
  | { tag: 6; type: "Mated"; male: number; female: number }
  | { tag: 7; type: "NonfiniteReset"; fish: number }
  | { tag: 8; type: "ObstaclePenetration"; fish: number }
  | { tag: 9; type: "FishInterpenetration"; a: number; b: number };

export interface Frame {
  /** World step index (exact below 2^53). */
  step: number;
  /** Simulated time, seconds. */
  time: number;
  fishes: FishFrame[];
  plants: PlantFrame[];
  food: FoodFrame[];
  hook: HookFrame | null;
  events: Event[];
}

/** Names of the courtship stage codes (docs/recording.md). */
export const COURTSHIP_STAGES = ["none", "looping", "circling", "ascending", "nuzzling"];

class Cursor {
  pos = 0;
  private readonly dv: DataView;
  constructor(private readonly buf: Uint8Array) {
    this.dv = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  }

  remaining(): number {
    return this.buf.length - this.pos;
  }

  fail(at: number, what: string): never {
    throw new ProtocolError(`frame payload: ${what}`, at);
  }

  need(n: number, what: string): void {
    if (this.remaining() < n) this.fail(this.pos, `${what}: needs ${n} bytes, ${this.remaining()} left in the frame`);
  }

  u8(what: string): number {
    this.need(1, what);
    return this.buf[this.pos++];
  }

  f32(what: string): number {
    this.need(4, what);
    const v = this.dv.getFloat32(this.pos, true);
    this.pos += 4;
    return v;
  }

  f32x3(what: string): [number, number, number] {
    this.need(12, what);
    return [this.f32(what), this.f32(what), this.f32(what)];
  }

  u64(what: string): number {
    this.need(8, what);
    const v = this.dv.getBigUint64(this.pos, true);
    this.pos += 8;
    return Number(v);
  }

  f64(what: string): number {
    this.need(8, what);
    const v = this.dv.getFloat64(this.pos, true);
    this.pos += 8;
    return v;
  }

  /** Unsigned LEB128, at most 10 bytes; exact up to 2^53, which covers every field read. */
  varint(what: string): number {
    const start = this.pos;
    let v = 0;
    let scale = 1;
    for (let i = 0; i < 10; i++) {
      const b = this.u8(what);
      if (i === 9 && b > 1) this.fail(start, `${what}: varint overflows 64 bits`);
      v += (b & 0x7f) * scale;
      scale *= 128;
      if ((b & 0x80) === 0) return v;
    }
    this.fail(start, `${what}: varint longer than 10 bytes`);
  }

  varU32(what: string): number {
    const start = this.pos;
    const v = this.varint(what);
    if (v > U32_MAX) this.fail(start, `${what}: ${v} does not fit 32 bits`);
    return v;
  }

  /** A count of items of at least `minLen` bytes each, checked against what is left. */
  count(what: string, minLen: number): number {
    const start = this.pos;
    const n = this.varint(what);
    if (n > Math.floor(this.remaining() / minLen)) {
      this.fail(start, `${what} ${n} cannot fit in the ${this.remaining()} bytes left`);
    }
    return n;
  }

  /** A node block of `n` nodes into `out` (3n floats). */
  nodes(out: Float32Array, n: number, what: string): void {
    if (n === 0) return;
    out[0] = this.f32(what);
    out[1] = this.f32(what);
    out[2] = this.f32(what);
    const base0 = out[0];
    const base1 = out[1];
    const base2 = out[2];
    const at = this.pos;
    const kb = this.u8(what);
    if (kb === ESCAPE) {
      this.need((n - 1) * 12, what);
      for (let i = 3; i < 3 * n; i++) out[i] = this.f32(what);
      return;
    }
    const k = kb > 127 ? kb - 256 : kb;
    if (k < STEP_EXPONENT_MIN || k > STEP_EXPONENT_MAX) {
      this.fail(at, `${what}: step exponent ${k} outside [${STEP_EXPONENT_MIN}, ${STEP_EXPONENT_MAX}]`);
    }
    const s = 2 ** k; // exact
    const len = Math.ceil(((n - 1) * 3 * POSITION_BITS) / 8);
    this.need(len, what);
    const buf = this.buf;
    let p = this.pos;
    let acc = 0;
    let bits = 0;
    for (let i = 3; i < 3 * n; i++) {
      while (bits < POSITION_BITS) {
        acc |= buf[p++] << bits; // bits < 15: at most 23 bits, within an int32
        bits += 8;
      }
      const raw = acc & Q_MASK;
      acc >>>= POSITION_BITS;
      bits -= POSITION_BITS;
      const q = raw > Q_MAX ? raw - (1 << POSITION_BITS) : raw;
      const c = i % 3;
      const base = c === 0 ? base0 : c === 1 ? base1 : base2;
      // In f64, then rounded to f32 by the store: as the Rust codec computes it.
      out[i] = base + q * s;
    }
    this.pos = p;
    if (acc !== 0) this.fail(p - 1, `${what}: padding bits of the packed offsets are not zero`);
  }
}

/** One frame payload (without the message's type byte). Every byte must be used. */
export function decodeFrame(payload: Uint8Array): Frame {
  const cur: Cursor = new Cursor(payload);
  const step = cur.u64("step");
  const time = cur.f64("time");

  const nFish = cur.count("fish count", FISH_MIN_LEN);
  const fishes: FishFrame[] = new Array(nFish);
  let nextId = 0;
  let species = 0;
  for (let i = 0; i < nFish; i++) {
    const at = cur.pos;
    const flags = cur.u8("fish flags");
    if ((flags & ~FISH_FLAGS_KNOWN) !== 0) {
      cur.fail(at, `fish ${i}: unknown flag bits 0x${flags.toString(16).padStart(2, "0")}`);
    }
    let id: number;
    if (flags & FISH_ID_NEXT) {
      if (nextId > U32_MAX) cur.fail(at, `fish ${i}: next id overflows 32 bits`);
      id = nextId;
    } else {
      id = cur.varU32("fish id");
    }
    const generation = flags & FISH_HAS_GENERATION ? cur.varU32("fish generation") : 0;
    if (flags & FISH_HAS_SPECIES) {
      const sat = cur.pos;
      const v = cur.varint("fish species");
      if (v > 0xffff) cur.fail(sat, `fish ${i}: species ${v} does not fit 16 bits`);
      species = v;
    }
    cur.need(6, "fish codes");
    const intention = cur.u8("fish codes");
    const behavior = cur.u8("fish codes");
    const motor = cur.u8("fish codes");
    const hunger = cur.u8("fish codes") / 255;
    const libido = cur.u8("fish codes") / 255;
    const fear = cur.u8("fish codes") / 255;
    const nodes = new Float32Array(3 * FISH_NODES);
    cur.nodes(nodes, FISH_NODES, `fish ${i} nodes`);
    fishes[i] = { id, generation, species, intention, behavior, motor, hunger, libido, fear, nodes };
    nextId = id + 1;
  }

  const nPlants = cur.count("plant count", 2);
  const plants: PlantFrame[] = new Array(nPlants);
  for (let i = 0; i < nPlants; i++) {
    const id = cur.varU32("plant id");
    const at = cur.pos;
    const n = cur.varint("plant node count");
    if (n > 0 && (n > cur.remaining() || blockLen(n) > cur.remaining())) {
      cur.fail(at, `plant node count ${n} cannot fit in the ${cur.remaining()} bytes left`);
    }
    const nodes = new Float32Array(3 * n);
    cur.nodes(nodes, n, `plant ${i} nodes`);
    plants[i] = { id, nodes };
  }

  const nFood = cur.count("food count", 13);
  const food: FoodFrame[] = new Array(nFood);
  for (let i = 0; i < nFood; i++) {
    const id = cur.varU32("food id");
    food[i] = { id, pos: cur.f32x3("food position") };
  }

  const hookAt = cur.pos;
  const hookTag = cur.u8("hook tag");
  let hook: HookFrame | null = null;
  if (hookTag === 1) {
    const line_top = cur.f32x3("hook line top");
    const pos = cur.f32x3("hook position");
    const at = cur.pos;
    const v = cur.varint("hooked fish");
    if (v - 1 > U32_MAX) cur.fail(at, "hooked fish id does not fit 32 bits");
    hook = { line_top, hook: pos, hooked_fish: v === 0 ? null : v - 1 };
  } else if (hookTag !== 0) {
    cur.fail(hookAt, `hook tag ${hookTag} is neither 0 nor 1`);
  }

  const nEvents = cur.count("event count", 2);
  const events: Event[] = new Array(nEvents);
  for (let i = 0; i < nEvents; i++) {
    const at = cur.pos;
    const tag = cur.u8("event tag");
    let e: Event;
    switch (tag) {
      case 1:
        e = { tag, type: "FoodEaten", fish: cur.varU32("event fish"), food: cur.varU32("event food") };
        break;
      case 2:
        e = { tag, type: "PreyEaten", predator: cur.varU32("event predator"), prey: cur.varU32("event prey") };
        break;
      case 3:
        e = { tag, type: "Hooked", fish: cur.varU32("event fish") };
        break;
      case 4:
        e = {
          tag,
          type: "IntentionChanged",
          fish: cur.varU32("event fish"),
          from: cur.u8("event intention"),
          to: cur.u8("event intention"),
        };
        break;
      case 5:
        e = { tag, type: "CourtshipStage", fish: cur.varU32("event fish"), stage: cur.u8("event stage") };
        break;
      case 6:
        e = { tag, type: "Mated", male: cur.varU32("event male"), female: cur.varU32("event female") };
        break;
      case 7:
        e = { tag, type: "NonfiniteReset", fish: cur.varU32("event fish") };
        break;
      case 8:
        e = { tag, type: "ObstaclePenetration", fish: cur.varU32("event fish") };
        break;
      case 9:
        e = { tag, type: "FishInterpenetration", a: cur.varU32("event fish"), b: cur.varU32("event fish") };
        break;
      default:
        cur.fail(at, `unknown event tag ${tag}`);
    }
    events[i] = e;
  }

  if (cur.remaining() !== 0) cur.fail(cur.pos, `${cur.remaining()} unexpected bytes after the events`);
  return { step, time, fishes, plants, food, hook, events };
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
