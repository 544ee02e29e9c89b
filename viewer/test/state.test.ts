import { describe, expect, it } from "vitest";
import { parseHeader, parseInspect, parseStatus } from "../src/protocol";
import { DEFAULT_SCENE } from "../src/scene";
import { bodyLength, createPageState, DrawPacer, isReplay, meanFrameMs, recordDrawnFrame } from "../src/state";
import { fixtureText } from "./fixtures";

describe("the page's state", () => {
  it("starts with nothing heard, nothing picked and the default scene", () => {
    const s = createPageState(1234);
    expect(s.header).toBeNull();
    expect(s.status).toBeNull();
    expect(s.frame).toBeNull();
    expect(s.pendingFrame).toBeNull();
    expect(s.pendingMs).toBe(0);
    expect(s.stats).toEqual({ frameCount: 0, renderedFrames: 0, lastFrameMs: 0, totalMs: 0 });
    expect(s.paused).toBe(false);
    expect(s.wireframe).toBe(false);
    expect(s.connection).toEqual({ ws: null, retryMs: 500, fatal: false });
    expect(s.banner).toEqual({ timer: undefined, sticky: false });
    expect(s.scene.info).toBe(DEFAULT_SCENE);
    expect(s.scene.staticGroup).toBeNull();
    expect(s.scene.lastText).toBeNull();
    expect(s.pick).toEqual({ selected: null, inspect: null, habitsShownFor: null, baseBox: null, downAt: null });
    expect(s.view).toEqual({ following: false, scripted: false, script: null, lastFollow: 1234, orbiting: false });
    expect(s.replay.index.current).toBe(0);
    expect(s.replay.scrubbing).toBe(false);
    expect(s.capture.recorder).toBeNull();
    expect(s.capture.chunks).toEqual([]);
  });

  it("two states share nothing", () => {
    const a = createPageState(0);
    const b = createPageState(0);
    a.stats.frameCount = 5;
    a.capture.chunks.push(new Blob(["x"]));
    expect(b.stats.frameCount).toBe(0);
    expect(b.capture.chunks).toEqual([]);
    expect(a.replay.index).not.toBe(b.replay.index);
  });

  it("counts drawn frames and their mean time", () => {
    const s = createPageState(0);
    expect(meanFrameMs(s.stats)).toBe(0);
    recordDrawnFrame(s.stats, 4);
    recordDrawnFrame(s.stats, 2);
    expect(s.stats.renderedFrames).toBe(2);
    expect(s.stats.lastFrameMs).toBe(2);
    expect(meanFrameMs(s.stats)).toBe(3);
  });

  it("is a replay when the last status says so", () => {
    const s = createPageState(0);
    expect(isReplay(s)).toBe(false);
    s.status = parseStatus('{"mode":"replay","frames":10}');
    expect(isReplay(s)).toBe(true);
    s.status = parseStatus('{"mode":"live"}');
    expect(isReplay(s)).toBe(false);
  });

  it("a body length comes from the inspect message, else the species, else 0.3", () => {
    const s = createPageState(0);
    expect(bodyLength(s, 0)).toBe(0.3);
    s.header = parseHeader(fixtureText("world-header.json"));
    const species = s.header.species.map((x) => x.body_length);
    expect(species.length).toBeGreaterThan(1);
    species.forEach((bl, i) => expect(bodyLength(s, i)).toBe(bl));
    expect(bodyLength(s, species.length)).toBe(0.3);
    s.pick.inspect = parseInspect('{"fish":3,"body_length":0.42}');
    expect(bodyLength(s, 0)).toBe(0.42);
    s.pick.inspect = parseInspect('{"fish":3}');
    expect(bodyLength(s, 1)).toBe(species[1]);
  });
});

describe("drawing on demand", () => {
  it("draws every animation frame while they come fast", () => {
    const p = new DrawPacer();
    let drawn = 0;
    for (let t = 16; t < 1000; t += 16) {
      p.tick(t);
      if (p.due(t, false, false)) drawn++;
    }
    expect(p.interval).toBeCloseTo(16, 5);
    expect(drawn).toBe(62);
  });

  it("when they come slowly, draws only for a new frame, a moved camera, or once a second", () => {
    const p = new DrawPacer();
    const draws: number[] = [];
    for (let t = 200; t <= 5000; t += 200) {
      p.tick(t);
      // A new frame at 2 s, the camera moved at 3.4 s.
      if (p.due(t, t === 2000, t === 3400)) draws.push(t);
    }
    expect(p.interval).toBeCloseTo(200, 5);
    // The first (before any interval is known), then once a second from the last draw, and
    // for the frame and the camera.
    expect(draws).toEqual([200, 1200, 2000, 3000, 3400, 4400]);
  });
});
