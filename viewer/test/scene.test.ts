/// <reference types="node" />
import { expect, it } from "vitest";
import { parseHeader } from "../src/protocol";
import { readScene, seabedHeight } from "../src/scene";
import { fixtureText } from "./fixtures";

it("reads the rocks, size and light of the resolved scene in a header", () => {
  const h = parseHeader(fixtureText("world-header.json"));
  const s = readScene(h.scene, h.scene_format);
  expect(s.error).toBeNull();
  expect(s.name).toBe("viewer-fixture");
  expect(s.size).toEqual([4, 3, 2]);
  expect(s.rocks).toEqual([
    { shape: "sphere", center: [1, 1, 0], radius: 0.3 },
    { shape: "capsule", a: [3, 2.5, 0], b: [3, 2.5, 0.8], radius: 0.15 },
    { shape: "box", center: [2, 0.4, 0.2], half_extents: [0.3, 0.2, 0.2], yaw_deg: 30 },
  ]);
  expect(s.seabed).toEqual([]);
  expect(s.camera).toBeNull();
});

it("an unreadable scene gives defaults and says why", () => {
  const s = readScene("[world", "toml");
  expect(s.error).toMatch(/could not be read/);
  expect(s.rocks).toEqual([]);
  expect(readScene("{}", "json").error).toMatch(/not read by this page/);
});

it("the seabed is bilinear in its height field", () => {
  const s = readScene('[world]\nsize = [2.0, 1.0, 3.0]\n[world.seabed]\nheights = [[0.0, 1.0], [0.5, 0.5]]\n');
  expect(seabedHeight(s, 0, 0)).toBe(0);
  expect(seabedHeight(s, 2, 0)).toBe(1);
  expect(seabedHeight(s, 1, 0)).toBeCloseTo(0.5, 12);
  expect(seabedHeight(s, 1, 0.5)).toBeCloseTo(0.5, 12);
  expect(seabedHeight(s, 0, 1)).toBe(0.5);
});

it("reads every shipped scene file: all its rocks, and the reef's height field", async () => {
  const { readdirSync, readFileSync } = await import("node:fs");
  const dir = new URL("../../scenes/", import.meta.url);
  const files = readdirSync(dir).filter((f) => f.endsWith(".toml"));
  expect(files.length).toBeGreaterThan(5);
  for (const f of files) {
    const text = readFileSync(new URL(f, dir), "utf8");
    const s = readScene(text);
    expect(s.error, f).toBeNull();
    expect(s.rocks.length, f).toBe(text.match(/^\[\[rock\]\]/gm)?.length ?? 0);
    if (/^heights\s*=/m.test(text)) {
      expect(s.seabed.length, f).toBeGreaterThanOrEqual(2);
      expect(s.seabed.every((row) => row.length === s.seabed[0].length), f).toBe(true);
    }
  }
});
