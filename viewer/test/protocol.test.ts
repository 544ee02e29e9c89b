import { describe, expect, it } from "vitest";
import {
  decodeFrame,
  decodeMessage,
  encodeCommand,
  FISH_NODES,
  MSG_FRAME,
  MSG_HEADER,
  parseHeader,
  parseInspect,
  parseStatus,
  ProtocolError,
  type Frame,
} from "../src/protocol";
import { fixtureBytes, fixtureJson, fixtureText, jsonNumber } from "./fixtures";

interface ExpectedFish {
  id: number;
  generation: number;
  species: number;
  intention: number;
  behavior: number;
  motor: number;
  hunger_byte: number;
  libido_byte: number;
  fear_byte: number;
  nodes: (number | string)[][];
}
interface Expected {
  step: number;
  time: number;
  fishes: ExpectedFish[];
  plants: { id: number; nodes: (number | string)[][] }[];
  food: { id: number; pos: (number | string)[] }[];
  hook: { line_top: number[]; hook: number[]; hooked_fish: number | null } | null;
  events: Record<string, number | string>[];
  life: unknown[];
}

const FRAMES = ["world-step0", "world-step30", "hand-made", "empty"];

/** Node coordinates must be exactly the f32 values Rust decoded (NaN where Rust has NaN). */
function expectNodes(got: Float32Array, want: (number | string)[][], what: string) {
  expect(got.length, what).toBe(3 * want.length);
  want.forEach((p, i) =>
    p.forEach((c, k) => {
      const w = jsonNumber(c);
      const g = got[3 * i + k];
      if (Number.isNaN(w)) expect(g, `${what} node ${i}[${k}]`).toBeNaN();
      else expect(g, `${what} node ${i}[${k}]`).toBe(w);
    }),
  );
}

function compare(frame: Frame, want: Expected) {
  expect(frame.step).toBe(want.step);
  expect(frame.time).toBe(want.time);
  expect(frame.fishes.length).toBe(want.fishes.length);
  frame.fishes.forEach((f, i) => {
    const w = want.fishes[i];
    const what = `fish ${i}`;
    expect({ id: f.id, generation: f.generation, species: f.species }, what).toEqual({
      id: w.id,
      generation: w.generation,
      species: w.species,
    });
    expect([f.intention, f.behavior, f.motor], what).toEqual([w.intention, w.behavior, w.motor]);
    expect(f.hunger, what).toBe(w.hunger_byte / 255);
    expect(f.libido, what).toBe(w.libido_byte / 255);
    expect(f.fear, what).toBe(w.fear_byte / 255);
    expectNodes(f.nodes, w.nodes, what);
  });
  expect(frame.plants.map((p) => p.id)).toEqual(want.plants.map((p) => p.id));
  frame.plants.forEach((p, i) => expectNodes(p.nodes, want.plants[i].nodes, `plant ${i}`));
  expect(frame.food).toEqual(want.food.map((f) => ({ id: f.id, pos: f.pos.map(jsonNumber) })));
  expect(frame.hook).toEqual(want.hook);
  expect(frame.events).toEqual(want.events);
  expect(frame.life).toEqual(want.life);
}

describe("frame payloads encoded by Rust", () => {
  for (const name of FRAMES) {
    it(`${name} decodes to what Rust decodes`, () => {
      compare(decodeFrame(fixtureBytes(`${name}.bin`)), fixtureJson<Expected>(`${name}.json`));
    });
  }

  it("the fixtures reach every branch of the format", () => {
    const f = decodeFrame(fixtureBytes("hand-made.bin"));
    // Every event tag, once at least.
    expect(new Set(f.events.map((e) => e.tag))).toEqual(new Set([1, 2, 3, 4, 5, 6, 7, 8, 9]));
    // Ids skipped and past one varint byte, generations, species changes.
    expect(f.fishes.map((x) => x.id)).toEqual([0, 1, 5, 200, 201, 202, 203, 70000]);
    expect(f.fishes.map((x) => x.generation)).toEqual([0, 3, 0, 300, 0, 1, 70000, 0]);
    expect(f.fishes.map((x) => x.species)).toEqual([0, 0, 1, 1, 0, 2, 300, 300]);
    // The escaped fish block is exact: one node a long way off.
    const huge = f.fishes[5].nodes;
    expect([huge[21], huge[22], huge[23]]).toEqual([Math.fround(1e30), Math.fround(-2.5e29), 3]);
    // The escaped plant block keeps NaN and infinities; plants of 0 and 1 nodes.
    const raw = f.plants[4].nodes;
    expect(raw[6]).toBeNaN();
    expect([raw[13], raw[14]]).toEqual([Infinity, -Infinity]);
    expect(f.plants[0].nodes.length).toBe(0);
    expect(Array.from(f.plants[1].nodes)).toEqual([2, 2, 0]);
    // Mental states: NaN stored as 0, clamped to [0, 1].
    expect([f.fishes[4].hunger, f.fishes[4].libido, f.fishes[4].fear]).toEqual([0, 1, 0]);
    expect(f.hook?.hooked_fish).toBe(200);
    expect(decodeFrame(fixtureBytes("empty.bin")).hook?.hooked_fish).toBeNull();
  });

  it("a world's frame holds 6 fishes of 23 nodes near where the scene put them", () => {
    const f = decodeFrame(fixtureBytes("world-step30.bin"));
    expect(f.fishes.length).toBe(6);
    for (const fish of f.fishes) {
      expect(fish.nodes.length).toBe(3 * FISH_NODES);
      // Inside the 4 × 3 × 2 m water.
      for (let i = 0; i < FISH_NODES; i++) {
        expect(fish.nodes[3 * i]).toBeGreaterThan(0);
        expect(fish.nodes[3 * i]).toBeLessThan(4);
        expect(fish.nodes[3 * i + 2]).toBeGreaterThan(0);
        expect(fish.nodes[3 * i + 2]).toBeLessThan(2);
      }
    }
    expect(f.time).toBeCloseTo(30 / 60, 12);
  });
});

/** The error a decode throws; fails the test if it throws anything but a ProtocolError. */
function decodeError(bytes: Uint8Array): ProtocolError | null {
  try {
    decodeFrame(bytes);
    return null;
  } catch (e) {
    expect(e).toBeInstanceOf(ProtocolError);
    return e as ProtocolError;
  }
}

describe("malformed payloads", () => {
  for (const name of FRAMES) {
    it(`${name} cut at every length is an error, never a wrong frame`, () => {
      const full = fixtureBytes(`${name}.bin`);
      for (let n = 0; n < full.length; n++) {
        const e = decodeError(full.slice(0, n));
        expect(e, `cut at ${n} of ${full.length}`).not.toBeNull();
      }
    });
  }

  it("trailing bytes are an error", () => {
    const full = fixtureBytes("world-step0.bin");
    const longer = new Uint8Array(full.length + 1);
    longer.set(full);
    expect(decodeError(longer)?.message).toMatch(/1 unexpected bytes after the life section/);
  });

  /** The empty frame's layout: step, time, 0 fishes, 0 plants, 0 food, hook 1 + 24 + 1, 0 events, 0 life entries. */
  const empty = () => fixtureBytes("empty.bin").slice();

  it("names the field and the byte of each defect", () => {
    let b = empty();
    b[16] = 1; // one fish, but no bytes for it
    expect(decodeError(b)?.message).toMatch(/fish count 1 cannot fit in the 30 bytes left \(at byte 16\)/);

    b = empty();
    b[19] = 2; // hook tag
    expect(decodeError(b)?.message).toMatch(/hook tag 2 is neither 0 nor 1 \(at byte 19\)/);

    // An unknown event tag (the event count is the second byte from the end, before the life section's).
    b = empty();
    const withEvent = new Uint8Array([...b.slice(0, b.length - 2), 1, 10, 0, 0]);
    expect(decodeError(withEvent)?.message).toMatch(/unknown event tag 10/);

    // An unknown life entry tag, and a census read back.
    b = empty();
    expect(decodeError(new Uint8Array([...b.slice(0, b.length - 1), 1, 9, 0]))?.message).toMatch(/unknown life entry tag 9/);
    const census = new Uint8Array(8 + 6 + 8);
    new DataView(census.buffer).setFloat64(0, 20.0, true);
    census.set([12, 2, 1, 0, 50, 3], 8);
    new DataView(census.buffer).setFloat64(14, 1.5, true);
    const f = decodeFrame(new Uint8Array([...b.slice(0, b.length - 1), 1, 3, ...census]));
    expect(f.life).toEqual([{ type: "Census", time: 20, alive: 12, larvae: 2, maxGeneration: 3 }]);

    // A varint of eleven bytes.
    b = empty();
    const longVarint = new Uint8Array([...b.slice(0, 16), ...new Array(10).fill(0xff), 0x01, ...b.slice(17)]);
    expect(decodeError(longVarint)?.message).toMatch(/fish count: varint (overflows 64 bits|longer than 10 bytes)/);
  });

  it("refuses unknown fish flags, step exponents out of range and non-zero padding", () => {
    const world = fixtureBytes("world-step0.bin");
    // Byte 16 is the fish count (6 < 128, one byte); byte 17 the first fish's flags.
    let b = world.slice();
    b[17] |= 0x08;
    expect(decodeError(b)?.message).toMatch(/fish 0: unknown flag bits 0x09/);

    // The first fish: flags 0x01 (id 0, generation 0, species 0), 6 code bytes, then its
    // node block: 12 bytes of base, then the step exponent.
    expect(world[17]).toBe(0x01);
    const kAt = 17 + 1 + 6 + 12;
    b = world.slice();
    b[kAt] = 49;
    expect(decodeError(b)?.message).toMatch(/fish 0 nodes: step exponent 49 outside \[-48, 48\] \(at byte 36\)/);

    // 66 offsets of 15 bits are 990 bits: the last of the 124 bytes holds 2 padding bits.
    b = world.slice();
    const last = kAt + 124;
    b[last] |= 0x80;
    expect(decodeError(b)?.message).toMatch(/padding bits of the packed offsets are not zero/);
  });

  it("random bytes give an error or a frame, never another exception", () => {
    let seed = 12345;
    const next = () => ((seed = (seed * 1103515245 + 12345) >>> 0), seed >>> 24);
    const src = fixtureBytes("hand-made.bin");
    for (let t = 0; t < 2000; t++) {
      const b = src.slice();
      const flips = 1 + (next() % 4);
      for (let k = 0; k < flips; k++) b[(next() * 256 + next()) % b.length] = next();
      try {
        decodeFrame(b);
      } catch (e) {
        expect(e).toBeInstanceOf(ProtocolError);
      }
    }
  });
});

describe("messages", () => {
  it("the header the Rust side writes parses", () => {
    const h = parseHeader(fixtureText("world-header.json"));
    expect(h.species.map((s) => s.name)).toEqual(["minnow", "predator", "default"]);
    expect(h.species[0].colors[0]).toEqual([0x4a, 0x7a, 0xb0]);
    expect(h.species[0].body_length).toBe(0.15);
    expect(h.codes.intentions[0]).toBe("none");
    expect(h.codes.motors).toEqual(["idle", "swim", "turn-left", "turn-right", "c-start"]);
    expect([h.has_plants, h.has_food, h.has_hook]).toEqual([true, true, true]);
    expect(h.fish_count).toBe(6);
    expect(h.scene).toMatch(/\[\[rock\]\]/);
  });

  it("a header with a bad field says which", () => {
    const h = JSON.parse(fixtureText("world-header.json"));
    h.species[1].colors = [[1, 2, 300]];
    expect(() => parseHeader(JSON.stringify(h))).toThrow(/species\[1\]: `colors` should be an array of \[r, g, b\] bytes/);
    delete h.dt;
    h.species = [];
    expect(() => parseHeader(JSON.stringify(h))).toThrow(/header: `dt` should be a finite number/);
    expect(() => parseHeader("{")).toThrow(ProtocolError);
  });

  it("binary messages are told by their first byte", () => {
    const payload = fixtureBytes("empty.bin");
    const msg = new Uint8Array(payload.length + 1);
    msg[0] = MSG_FRAME;
    msg.set(payload, 1);
    const m = decodeMessage(msg.buffer);
    expect(m.type).toBe("frame");
    if (m.type === "frame") expect(m.frame.step).toBe(2 ** 40);

    const header = new TextEncoder().encode(fixtureText("world-header.json"));
    const hm = new Uint8Array(header.length + 1);
    hm[0] = MSG_HEADER;
    hm.set(header, 1);
    expect(decodeMessage(hm).type).toBe("header");

    expect(decodeMessage(new Uint8Array([99, 1, 2]))).toEqual({ type: "unknown", code: 99 });
    expect(() => decodeMessage(new Uint8Array([]))).toThrow(/empty message/);
    expect(() => decodeMessage(new Uint8Array([MSG_HEADER, 0xff, 0xfe]))).toThrow(/header: not UTF-8/);
  });

  it("the server's protocol-mismatch text is an error message", () => {
    const m = decodeMessage('{"error":"protocol mismatch: this server speaks shoal.v1"}');
    expect(m).toEqual({ type: "error", message: "protocol mismatch: this server speaks shoal.v1" });
    expect(() => decodeMessage("hello")).toThrow(/unexpected text message/);
  });

  it("status from an older server gets defaults; a newer one is read whole", () => {
    expect(parseStatus('{"steps_per_s": 59.5, "paused": false, "speed": 1, "frame": 0, "frames": 0}')).toEqual({
      steps_per_s: 59.5,
      paused: false,
      speed: 1,
      frame: 0,
      frames: 0,
      mode: "live",
      time: null,
      fish: null,
    });
    const s = parseStatus('{"steps_per_s":30,"paused":true,"speed":2,"frame":7,"frames":90,"mode":"replay","time":1.5,"fish":10}');
    expect(s).toEqual({ steps_per_s: 30, paused: true, speed: 2, frame: 7, frames: 90, mode: "replay", time: 1.5, fish: 10 });
  });

  it("inspect messages", () => {
    const i = parseInspect(
      JSON.stringify({
        fish: 3,
        species: "default",
        male: true,
        intention: "eat",
        behavior: "eating-food",
        motor: "swim",
        hunger: 0.7,
        libido: 0.1,
        fear: 0,
        target: [1, 2, 0.5],
        target_kind: "food",
        habits: { likes_light: "dark", likes_temperature: "none", schools: false, persistence: 1, p0: 0.00067, sensitivity_box: [1, 0.5, 0.4] },
        view: { range: 6, angle_deg: 300 },
        body_length: 0.3,
      }),
    );
    expect(i.fish).toBe(3);
    expect(i.male).toBe(true);
    expect(i.target).toEqual([1, 2, 0.5]);
    expect(i.habits?.likes_light).toBe("dark");
    expect(i.view).toEqual({ range: 6, angle_deg: 300 });
    expect(i.life).toBeNull();
    const bare = parseInspect('{"fish": 2, "target": null}');
    expect([bare.target, bare.habits, bare.male]).toEqual([null, null, null]);
    const born = parseInspect(
      JSON.stringify({
        fish: 5,
        life: { serial: 31, generation: 2, parents: [4, 9], age_s: 75.5, stage: "larva, stage 2 of 4", genes: { f0: 0.3, schools: 1, bad: "x" }, color: [200, 120, 40], pattern: "stripes" },
      }),
    );
    expect(born.life).toEqual({
      serial: 31,
      generation: 2,
      parents: [4, 9],
      age_s: 75.5,
      stage: "larva, stage 2 of 4",
      genes: [["f0", 0.3], ["schools", 1]],
      color: [200, 120, 40],
      pattern: "stripes",
    });
    const founder = parseInspect('{"fish": 1, "life": {"serial": 0, "generation": 0, "parents": null}}');
    expect([founder.life?.parents, founder.life?.stage, founder.life?.genes]).toEqual([null, "adult", []]);
    expect(parseInspect('{"fish": 1, "life": {"serial": -1, "generation": 0}}').life).toBeNull();
    expect(() => parseInspect('{"fish": -1}')).toThrow(/`fish` should be a fish id/);
  });

  it("commands", () => {
    expect(encodeCommand({ cmd: "seek", frame: 12 })).toBe('{"cmd":"seek","frame":12}');
    expect(JSON.parse(encodeCommand({ cmd: "habits", fish: 4, habits: { schools: true } }))).toEqual({
      cmd: "habits",
      fish: 4,
      habits: { schools: true },
    });
  });
});
