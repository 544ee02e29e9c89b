import { expect, it } from "vitest";
import { ReplayIndex } from "../src/replay";

it("follows the recording's index between statuses, skipped frames included", () => {
  // A recording of 600 frames, one every 2 steps of 1/60 s.
  const dt = 2 / 60;
  const r = new ReplayIndex();
  expect(r.status(0, 0, 600)).toBe(0);
  expect(r.frame(dt)).toBe(1); // not learned yet: counted
  expect(r.status(30, 30 * dt, 600)).toBe(30);
  // At 4× the server sends every fourth frame or so.
  expect(r.frame(34 * dt)).toBe(34);
  expect(r.frame(39 * dt)).toBe(39);
  // A seek backwards: the next frame is the one asked for.
  r.seek(100);
  expect(r.current).toBe(100);
  expect(r.frame(100 * dt)).toBe(100);
  expect(r.frame(101 * dt)).toBe(101);
  // Never past the end.
  expect(r.frame(700 * dt)).toBe(599);
});

it("a status without a time still sets the index", () => {
  const r = new ReplayIndex();
  expect(r.status(7, null, 10)).toBe(7);
  expect(r.frame(1.0)).toBe(7);
  expect(r.frame(1.1)).toBe(8);
});
