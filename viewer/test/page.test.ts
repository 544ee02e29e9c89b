// The page modules' helpers that need no browser: the ticker's lines, capture's file name and
// type, the keyboard shortcuts, a click told from a drag, the follow camera's easing, and the
// overlays placed on a picked fish.
import { describe, expect, it } from "vitest";
import { Scene, Vector3 } from "three";
import { FOLLOW_EASE_S, followFraction } from "../src/cameras";
import { captureFileName, captureType, CAPTURE_TYPES } from "../src/capture";
import { toThree } from "../src/coords";
import { shortcutFor } from "../src/dom";
import type { FishPose } from "../src/fishes";
import { censusText, lifeNews, TICKER_LINES, tickerLines } from "../src/hud";
import { habitsWaitingNote, isClick, lifeText } from "../src/inspector";
import { createOverlays, TARGET_COLOR, TARGET_FISH_COLOR } from "../src/overlays";
import { decodeFrame, parseInspect, type Frame } from "../src/protocol";
import { fixtureBytes } from "./fixtures";

describe("the event ticker's lines", () => {
  it("are the frame's news, stamped with its time, oldest first", () => {
    const f = decodeFrame(fixtureBytes("hand-made.bin"));
    const t = `${f.time.toFixed(1)} s  `;
    // Seven events and two life entries (a hatching, a starvation): the last eight.
    expect(tickerLines(f)).toEqual([
      ["PreyEaten", `${t}fish 5 ate fish 200`],
      ["Hooked", `${t}fish 200 is hooked`],
      ["CourtshipStage", `${t}fish 201 courtship: nuzzling`],
      ["Mated", `${t}fish 201 and fish 1 mated`],
      ["NonfiniteReset", `${t}fish 70000 was reset (non-finite body)`],
      ["CourtshipStage", `${t}fish 0 ended its courtship`],
      ["Born", `${t}#300 hatched: generation 7, child of #0 and #129`],
      ["Died", `${t}#300 starved`],
    ]);
  });

  it("keep only the last eight of a busy frame", () => {
    const f = decodeFrame(fixtureBytes("hand-made.bin"));
    const busy: Frame = { ...f, time: 1.25, life: [], events: Array.from({ length: 12 }, (_, i) => ({ type: "Hooked", tag: 3, fish: i }) as Frame["events"][number]) };
    const lines = tickerLines(busy);
    expect(lines.length).toBe(TICKER_LINES);
    expect(lines[0][1]).toBe("1.3 s  fish 4 is hooked");
    expect(lines[7][1]).toBe("1.3 s  fish 11 is hooked");
    expect(tickerLines({ ...f, events: [], life: [] })).toEqual([]);
  });
});

describe("capture", () => {
  it("records the best WebM type the browser has", () => {
    expect(captureType(() => true)).toBe("video/webm;codecs=vp9");
    expect(captureType((t) => t !== CAPTURE_TYPES[0])).toBe("video/webm;codecs=vp8");
    expect(captureType((t) => t === "video/webm")).toBe("video/webm");
    expect(captureType(() => false)).toBeUndefined();
  });

  it("names the video after the scene and the time, without colons or dots", () => {
    const when = new Date(Date.UTC(2025, 0, 2, 3, 4, 5, 678));
    expect(captureFileName("reef", when)).toBe("shoal-reef-2025-01-02T03-04-05-678Z.webm");
    expect(captureFileName("", when)).toBe("shoal-view-2025-01-02T03-04-05-678Z.webm");
  });
});

describe("keyboard shortcuts", () => {
  it("are space, '.', w, f, c and Esc", () => {
    expect([" ", ".", "w", "f", "c", "Escape"].map(shortcutFor)).toEqual(["pause", "step", "wireframe", "follow", "sceneCamera", "close"]);
    for (const key of ["W", "x", "Enter", "toString", "constructor", ""]) expect(shortcutFor(key), key).toBeNull();
  });
});

describe("picking", () => {
  it("a pointer that moved at most 5 px clicked; one that moved more dragged", () => {
    expect(isClick([100, 100], 103, 104)).toBe(true);
    expect(isClick([100, 100], 104, 104)).toBe(false);
    expect(isClick(null, 100, 100)).toBe(false);
  });

  it("a newly picked fish's habits wait for the server, or are for live runs only", () => {
    expect(habitsWaitingNote(false)).toBe("(waiting for the server)");
    expect(habitsWaitingNote(true)).toBe("(live runs only)");
  });
});

describe("the follow camera", () => {
  it("eases by 1 − e^(−dt/τ), the same over one long step as over many short ones", () => {
    expect(followFraction(0)).toBe(0);
    expect(followFraction(FOLLOW_EASE_S)).toBeCloseTo(1 - Math.exp(-1), 12);
    const left = (1 - followFraction(0.01)) ** 10;
    expect(1 - left).toBeCloseTo(followFraction(0.1), 12);
  });
});

describe("the overlays of a picked fish", () => {
  const pose: FishPose = {
    id: 3,
    species: 0,
    centre: new Vector3(1, 2, 3),
    snout: new Vector3(1.2, 2, 3),
    forward: new Vector3(1, 0, 0),
    up: new Vector3(0, 1, 0),
  };
  const inspect = parseInspect(
    JSON.stringify({
      fish: 3,
      target: [4, 5, 6],
      target_kind: "fish",
      view: { range: 2.5, angle_deg: 300 },
      habits: { sensitivity_box: [1, 0.5, 0.25] },
    }),
  );

  it("are hidden until a fish is picked, and when it is gone", () => {
    const scene = new Scene();
    const o = createOverlays(scene);
    expect(scene.children).toEqual([o.targetLine, o.viewVolume, o.collisionBox, o.marker]);
    expect([o.targetLine, o.viewVolume, o.collisionBox, o.marker].map((x) => x.visible)).toEqual([false, false, false, false]);
    o.place(pose, inspect, 0.2, { view: true, box: true });
    o.place(null, inspect, 0.2, { view: true, box: true });
    expect([o.targetLine, o.viewVolume, o.collisionBox, o.marker].map((x) => x.visible)).toEqual([false, false, false, false]);
  });

  it("pin the fish, draw its target line, view volume and collision box where the server says", () => {
    const o = createOverlays(new Scene());
    o.place(pose, inspect, 0.2, { view: true, box: true });
    expect(o.marker.visible).toBe(true);
    expect(o.marker.position.toArray()).toEqual([1, 2, 3]);
    expect(o.marker.scale.x).toBeCloseTo(0.08, 12);
    // From the snout to the target (simulation coordinates turned to three.js'), red for a fish.
    expect(o.targetLine.visible).toBe(true);
    const a = o.targetLine.geometry.getAttribute("position");
    expect([a.getX(0), a.getY(0), a.getZ(0)]).toEqual([Math.fround(1.2), 2, 3]);
    expect([a.getX(1), a.getY(1), a.getZ(1)]).toEqual(toThree(4, 5, 6).toArray());
    expect(o.targetLine.material.color.getHex()).toBe(TARGET_FISH_COLOR);
    // The view volume: about the snout, its range, 150° either side of the heading.
    expect(o.viewVolume.visible).toBe(true);
    expect(o.viewVolume.position.toArray()).toEqual([1.2, 2, 3]);
    expect(o.viewVolume.scale.x).toBe(2.5);
    expect(o.viewVolume.geometry.parameters.thetaLength).toBeCloseTo((150 * Math.PI) / 180, 12);
    expect(new Vector3(0, 1, 0).applyQuaternion(o.viewVolume.quaternion).distanceTo(pose.forward)).toBeLessThan(1e-9);
    // The collision box: half extents in body lengths (forward, vertical, sideways here).
    expect(o.collisionBox.visible).toBe(true);
    const extents = new Vector3(1, 1, 1).applyMatrix4(o.collisionBox.matrix).sub(pose.centre);
    expect([Math.abs(extents.x), Math.abs(extents.y), Math.abs(extents.z)].map((v) => +v.toFixed(9))).toEqual([0.2, 0.05, 0.1]);
  });

  it("follow the checkboxes, narrow the view volume to the fish's angle, and a point target is yellow", () => {
    const o = createOverlays(new Scene());
    const narrow = parseInspect(JSON.stringify({ fish: 3, target: [0, 0, 0], view: { range: 1, angle_deg: 90 } }));
    o.place(pose, narrow, 0.2, { view: true, box: true });
    expect(o.targetLine.material.color.getHex()).toBe(TARGET_COLOR);
    expect(o.viewVolume.geometry.parameters.thetaLength).toBeCloseTo(Math.PI / 4, 12);
    expect(o.collisionBox.visible).toBe(false); // no habits, no box
    o.place(pose, inspect, 0.2, { view: false, box: false });
    expect(o.viewVolume.visible).toBe(false);
    expect(o.collisionBox.visible).toBe(false);
    expect(o.targetLine.visible).toBe(true);
  });
});

describe("the inspector's life rows", () => {
  it("name the fish's serial, generation and parents, and its age and stage", () => {
    const base = { genes: [], color: null, pattern: null };
    expect(lifeText({ ...base, serial: 31, generation: 2, parents: [4, 9], age_s: 75.4, stage: "larva, stage 2 of 4" })).toEqual({
      lineage: "#31, generation 2, child of #4 and #9",
      age: "75 s, larva, stage 2 of 4",
    });
    expect(lifeText({ ...base, serial: 0, generation: 0, parents: null, age_s: 600, stage: "adult" })).toEqual({
      lineage: "#0, generation 0, founder",
      age: "10.0 min, adult",
    });
  });
});

describe("the HUD's life", () => {
  it("reads a census and names hatchings and starvations, not founders or the eaten", () => {
    expect(censusText({ alive: 83, larvae: 5, maxGeneration: 14 })).toBe("83 in the life · 5 larvae · generation ≤ 14");
    const born = { type: "Born" as const, species: 0, male: true, serial: 31, generation: 2, born: 10 };
    expect(lifeNews({ ...born, fish: 7, parents: [4, 9] })).toBe("fish 7 (#31) hatched: generation 2, child of #4 and #9");
    expect(lifeNews({ ...born, fish: 7, parents: null })).toBeNull();
    expect(lifeNews({ type: "Died", serial: 3, time: 1, death: "eaten" })).toBeNull();
  });
});
