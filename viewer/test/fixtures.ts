/// <reference types="node" />
// Reading the fixtures that crates/shoal/tests/viewer_fixtures.rs writes.
import { readFileSync } from "node:fs";
import { fileURLToPath } from "node:url";

const dir = fileURLToPath(new URL("./fixtures/", import.meta.url));

export function fixtureBytes(name: string): Uint8Array {
  const b = readFileSync(dir + name);
  return new Uint8Array(b.buffer, b.byteOffset, b.byteLength);
}

export function fixtureText(name: string): string {
  return readFileSync(dir + name, "utf8");
}

export function fixtureJson<T = unknown>(name: string): T {
  return JSON.parse(fixtureText(name)) as T;
}

/** A coordinate as the fixture JSON writes it: the exact number, or a string for non-finite ones. */
export function jsonNumber(v: number | string): number {
  if (typeof v === "number") return v;
  if (v === "NaN") return NaN;
  if (v === "Infinity") return Infinity;
  if (v === "-Infinity") return -Infinity;
  throw new Error(`not a fixture number: ${v}`);
}
