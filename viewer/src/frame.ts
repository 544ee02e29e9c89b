// The frame payloads of shoal.v1: exactly the frames of a `.shoal` recording, whose byte
// layout is in docs/recording.md (quantized node blocks, varints, tagged events), and the
// ProtocolError that every decoder of the protocol throws. protocol.ts decodes the
// messages around them; test/protocol.test.ts checks this decoder against payloads encoded
// by the Rust codec.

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
  /** The life section (format version 2, docs/recording.md): births, deaths, censuses, counts. */
  life: LifeEntry[];
}

/** A life entry: a fish born into the ledger (with its generation and parents), one dead, a
 * census, life's counts. The page keeps the parts it shows; the genome stays in the file. */
export type LifeEntry =
  | { type: "Born"; fish: number | null; species: number; male: boolean; serial: number; parents: [number, number] | null; generation: number; born: number }
  | { type: "Died"; serial: number; time: number; death: "eaten" | "starved" }
  | { type: "Census"; time: number; alive: number; larvae: number; maxGeneration: number }
  | { type: "Counts"; counts: number[] };

/** The genome's continuous genes a born entry carries (docs/recording.md). */
const GENOME_F64S = 14;

function decodeLifeEntry(cur: Cursor): LifeEntry {
  const at = cur.pos;
  const tag = cur.u8("life entry tag");
  switch (tag) {
    case 1: {
      const fat = cur.pos;
      const f = cur.varint("born fish");
      if (f - 1 > U32_MAX) cur.fail(fat, "born fish id does not fit 32 bits");
      const species = cur.varU32("born species");
      const sat = cur.pos;
      const sex = cur.u8("born sex");
      if (sex > 1) cur.fail(sat, `born sex ${sex} is neither 0 nor 1`);
      const serial = cur.varint("born serial");
      const pat = cur.pos;
      const ptag = cur.u8("born parents tag");
      let parents: [number, number] | null = null;
      if (ptag === 1) parents = [cur.varint("born mother"), cur.varint("born father")];
      else if (ptag !== 0) cur.fail(pat, `born parents tag ${ptag} is neither 0 nor 1`);
      const generation = cur.varU32("born generation");
      const born = cur.f64("born time");
      cur.u8("born stage");
      cur.f64("born starving");
      const gat = cur.pos;
      const n = cur.varint("genome gene count");
      if (n !== GENOME_F64S) cur.fail(gat, `genome gene count ${n} is not ${GENOME_F64S}`);
      cur.need(8 * GENOME_F64S + 4, "genome");
      cur.pos += 8 * GENOME_F64S + 4;
      return { type: "Born", fish: f === 0 ? null : f - 1, species, male: sex === 1, serial, parents, generation, born };
    }
    case 2: {
      const serial = cur.varint("died serial");
      const time = cur.f64("died time");
      const cat = cur.pos;
      const c = cur.u8("died cause");
      if (c > 1) cur.fail(cat, `died cause ${c} is neither 0 (eaten) nor 1 (starved)`);
      return { type: "Died", serial, time, death: c === 0 ? "eaten" : "starved" };
    }
    case 3: {
      const time = cur.f64("census time");
      const v: number[] = [];
      for (let i = 0; i < 6; i++) v.push(cur.varU32("census count"));
      cur.f64("census mean generation");
      return { type: "Census", time, alive: v[0], larvae: v[1], maxGeneration: v[5] };
    }
    case 4: {
      const nat = cur.pos;
      const n = cur.varint("life count count");
      if (n !== 10) cur.fail(nat, `life count count ${n} is not 10`);
      const counts: number[] = [];
      for (let i = 0; i < 10; i++) counts.push(cur.varint("life count"));
      return { type: "Counts", counts };
    }
    default:
      return cur.fail(at, `unknown life entry tag ${tag}`);
  }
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

  /** A node block of `n` nodes of `kind` number `index` ("fish 3 nodes") into `out` (3n
   * floats). The label is only made for an error: making it for every fish of a crowd cost
   * more than decoding its nodes. */
  nodes(out: Float32Array, n: number, kind: string, index: number): void {
    if (n === 0) return;
    const what = (): string => `${kind} ${index} nodes`;
    const at = this.pos;
    if (this.remaining() < 13) this.need(13, what());
    const dv = this.dv;
    const base0 = (out[0] = dv.getFloat32(at, true));
    const base1 = (out[1] = dv.getFloat32(at + 4, true));
    const base2 = (out[2] = dv.getFloat32(at + 8, true));
    const kb = this.buf[at + 12];
    this.pos = at + 13;
    if (kb === ESCAPE) {
      if (this.remaining() < (n - 1) * 12) this.need((n - 1) * 12, what());
      for (let i = 3; i < 3 * n; i++) {
        out[i] = dv.getFloat32(this.pos, true);
        this.pos += 4;
      }
      return;
    }
    const k = kb > 127 ? kb - 256 : kb;
    if (k < STEP_EXPONENT_MIN || k > STEP_EXPONENT_MAX) {
      this.fail(at + 12, `${what()}: step exponent ${k} outside [${STEP_EXPONENT_MIN}, ${STEP_EXPONENT_MAX}]`);
    }
    const s = 2 ** k; // exact
    const len = Math.ceil(((n - 1) * 3 * POSITION_BITS) / 8);
    if (this.remaining() < len) this.need(len, what());
    const buf = this.buf;
    let p = this.pos;
    let acc = 0;
    let bits = 0;
    // Offsets of 15 bits, packed low bits first (acc never holds more than 22 bits).
    for (let i = 3; i < 3 * n; i++) {
      if (bits < POSITION_BITS) {
        acc |= buf[p++] << bits;
        bits += 8;
        if (bits < POSITION_BITS) {
          acc |= buf[p++] << bits;
          bits += 8;
        }
      }
      const raw = acc & Q_MASK;
      acc >>= POSITION_BITS;
      bits -= POSITION_BITS;
      const q = raw > Q_MAX ? raw - (1 << POSITION_BITS) : raw;
      const c = i % 3;
      // In f64, then rounded to f32 by the store: as the Rust codec computes it.
      out[i] = (c === 0 ? base0 : c === 1 ? base1 : base2) + q * s;
    }
    this.pos = p;
    if (acc !== 0) this.fail(p - 1, `${what()}: padding bits of the packed offsets are not zero`);
  }
}

/** One frame payload (without the message's type byte). Every byte must be used. */
export function decodeFrame(payload: Uint8Array): Frame {
  const cur: Cursor = new Cursor(payload);
  const step = cur.u64("step");
  const time = cur.f64("time");

  const nFish = cur.count("fish count", FISH_MIN_LEN);
  const fishes: FishFrame[] = new Array(nFish);
  // One buffer for every fish's nodes, each fish a view of it: a buffer each cost more than
  // the rest of the decoding.
  const block = new Float32Array(3 * FISH_NODES * nFish);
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
    const nodes = block.subarray(3 * FISH_NODES * i, 3 * FISH_NODES * (i + 1));
    cur.nodes(nodes, FISH_NODES, "fish", i);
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
    cur.nodes(nodes, n, "plant", i);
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

  const nLife = cur.count("life entry count", 2);
  const life: LifeEntry[] = new Array(nLife);
  for (let i = 0; i < nLife; i++) life[i] = decodeLifeEntry(cur);

  if (cur.remaining() !== 0) cur.fail(cur.pos, `${cur.remaining()} unexpected bytes after the life section`);
  return { step, time, fishes, plants, food, hook, events, life };
}
