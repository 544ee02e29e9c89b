import { expect, it } from "vitest";
import { NODES, SPRINGS } from "../src/topology";
import { fixtureJson } from "./fixtures";

it("the spring list is the Rust body's, muscles included", () => {
  const rust = fixtureJson<{ nodes: number; springs: { a: number; b: number; muscle: boolean }[] }>("topology.json");
  expect(NODES).toBe(rust.nodes);
  expect(SPRINGS).toEqual(rust.springs);
  expect(SPRINGS.length).toBe(91);
  expect(SPRINGS.filter((s) => s.muscle).length).toBe(12);
});
