/// <reference types="node" />
import { readFileSync } from "node:fs";
import { describe, expect, it } from "vitest";
import { cameraAt, readCameraScript, type CameraScript } from "../src/camera";
import { readScene } from "../src/scene";

const goFish = readFileSync(new URL("../../scenes/go-fish.toml", import.meta.url), "utf8");

const close3 = (a: number[], b: number[]) => {
  expect(a).toHaveLength(3);
  for (let i = 0; i < 3; i++) expect(a[i]).toBeCloseTo(b[i], 12);
};

const script: CameraScript = [
  { time: 0, position: [0, 0, 0], look_at: [1, 0, 0], fov_deg: 50 },
  { time: 10, position: [10, 0, 2], look_at: [1, 5, 0], fov_deg: 30 },
  { time: 20, position: [10, 10, 2], look_at: [1, 5, 4], fov_deg: 30 },
];

describe("reading the script", () => {
  it("reads the go-fish.toml keyframes, fov_deg defaulting to 50", () => {
    const s = readCameraScript(goFish);
    expect(s).toEqual([
      { time: 0, position: [4, -3, 2.5], look_at: [4, 3, 1.8], fov_deg: 50 },
      { time: 60, position: [6, -2, 2], look_at: [4, 3, 1.5], fov_deg: 40 },
    ]);
    // The same through the scene reader the page uses.
    expect(readScene(goFish).cameraScript).toEqual(s);
  });

  it("reads every shipped scene's script, where it has one", async () => {
    const { readdirSync } = await import("node:fs");
    const dir = new URL("../../scenes/", import.meta.url);
    let scripted = 0;
    for (const f of readdirSync(dir).filter((n) => n.endsWith(".toml"))) {
      const text = readFileSync(new URL(f, dir), "utf8");
      const s = readCameraScript(text);
      if (/^\[\[camera\.script\]\]/m.test(text)) {
        expect(s, f).not.toBeNull();
        expect(s?.length, f).toBe(text.match(/^\[\[camera\.script\]\]/gm)?.length);
        scripted++;
      } else expect(s, f).toBeNull();
    }
    expect(scripted).toBeGreaterThanOrEqual(2); // go-fish and reef
  });

  it("no script, an unreadable or a malformed one: null, without throwing", () => {
    expect(readCameraScript('name = "x"\n')).toBeNull();
    expect(readCameraScript("[camera]\n")).toBeNull();
    expect(readCameraScript("[camera\n")).toBeNull();
    expect(readScene("[camera\n").cameraScript).toBeNull();
    const key = (t: string, extra = "") => `[[camera.script]]\n${t}position = [0.0, 0.0, 1.0]\nlook_at = [1.0, 0.0, 1.0]\n${extra}`;
    expect(readCameraScript(key("time = 0.0\n"))).toHaveLength(1);
    expect(readCameraScript(key(""))).toBeNull(); // no time
    expect(readCameraScript("[[camera.script]]\ntime = 0.0\nposition = [0.0, 0.0]\nlook_at = [1.0, 0.0, 1.0]\n")).toBeNull();
    expect(readCameraScript(key("time = 0.0\n", 'fov_deg = "wide"\n'))).toBeNull();
    expect(readCameraScript(key("time = 5.0\n") + key("time = 5.0\n"))).toBeNull(); // times must increase
    expect(readCameraScript("camera = 3\n")).toBeNull();
    expect(readCameraScript("[camera]\nscript = [1, 2]\n")).toBeNull();
  });
});

describe("cameraAt", () => {
  it("is each keyframe at its time", () => {
    for (const k of script) {
      const v = cameraAt(script, k.time);
      close3(v.position, k.position);
      close3(v.lookAt, k.look_at);
      expect(v.fov).toBeCloseTo(k.fov_deg, 12);
    }
  });

  it("is halfway at a segment's midpoint (smoothstep is ½ at ½)", () => {
    const v = cameraAt(script, 5);
    close3(v.position, [5, 0, 1]);
    close3(v.lookAt, [1, 2.5, 0]);
    expect(v.fov).toBeCloseTo(40, 12);
    const w = cameraAt(script, 15);
    close3(w.position, [10, 5, 2]);
    close3(w.lookAt, [1, 5, 2]);
    expect(w.fov).toBeCloseTo(30, 12);
  });

  it("eases: smoothstep of the segment's elapsed fraction, along the straight segment", () => {
    // u = ¼: s = 3/16 − 2/64 = 0.15625.
    const v = cameraAt(script, 2.5);
    close3(v.position, [1.5625, 0, 0.3125]);
    expect(v.fov).toBeCloseTo(50 - 20 * 0.15625, 12);
    // Monotone in time and continuous at the keyframes.
    let prev = -Infinity;
    for (let t = 0; t <= 10; t += 0.25) {
      const x = cameraAt(script, t).position[0];
      expect(x).toBeGreaterThanOrEqual(prev);
      prev = x;
    }
    close3(cameraAt(script, 10 - 1e-9).position, [10, 0, 2]);
    close3(cameraAt(script, 10 + 1e-9).position, [10, 0, 2]);
  });

  it("holds the first keyframe before it and the last after it", () => {
    const late: CameraScript = script.map((k) => ({ ...k, time: k.time + 3 }));
    expect(cameraAt(late, 0)).toEqual({ position: [0, 0, 0], lookAt: [1, 0, 0], fov: 50 });
    expect(cameraAt(late, -5)).toEqual({ position: [0, 0, 0], lookAt: [1, 0, 0], fov: 50 });
    expect(cameraAt(late, Number.NaN)).toEqual({ position: [0, 0, 0], lookAt: [1, 0, 0], fov: 50 });
    expect(cameraAt(late, 1e9)).toEqual({ position: [10, 10, 2], lookAt: [1, 5, 4], fov: 30 });
    // A one-keyframe script is that view at all times.
    const one = script.slice(0, 1);
    for (const t of [-1, 0, 1, 100]) expect(cameraAt(one, t)).toEqual({ position: [0, 0, 0], lookAt: [1, 0, 0], fov: 50 });
  });

  it("returns fresh arrays, not the script's", () => {
    const v = cameraAt(script, 0);
    v.position[0] = 99;
    expect(script[0].position[0]).toBe(0);
  });

  it("plays the go-fish.toml shot: from its first view to its second over 60 s", () => {
    const s = readCameraScript(goFish) as CameraScript;
    expect(cameraAt(s, 0)).toEqual({ position: [4, -3, 2.5], lookAt: [4, 3, 1.8], fov: 50 });
    const mid = cameraAt(s, 30);
    close3(mid.position, [5, -2.5, 2.25]);
    close3(mid.lookAt, [4, 3, 1.65]);
    expect(mid.fov).toBeCloseTo(45, 12);
    expect(cameraAt(s, 90)).toEqual({ position: [6, -2, 2], lookAt: [4, 3, 1.5], fov: 40 });
  });

  it("finds the right segment in a long script", () => {
    const long: CameraScript = Array.from({ length: 10_000 }, (_, i) => ({
      time: i,
      position: [i, 0, 0],
      look_at: [i, 1, 0],
      fov_deg: 50,
    }));
    close3(cameraAt(long, 1234.5).position, [1234.5, 0, 0]);
    close3(cameraAt(long, 9998.5).position, [9998.5, 0, 0]);
    close3(cameraAt(long, 0.5).position, [0.5, 0, 0]);
  });
});
