// Film mode (film.ts): the messages `shoal render` sends are decoded and each frame is drawn
// at its own simulated time, whatever the clock says.
import { describe, expect, it } from "vitest";
import { filmApi, isFilm } from "../src/film";
import type { Frame, Header } from "../src/protocol";
import { fixtureBytes, fixtureText } from "./fixtures";

function b64(type: number, body: Uint8Array): string {
  const m = new Uint8Array(body.length + 1);
  m[0] = type;
  m.set(body, 1);
  return Buffer.from(m).toString("base64");
}

describe("film mode", () => {
  it("is asked for by ?film", () => {
    expect(isFilm("?film")).toBe(true);
    expect(isFilm("?ws=ws://x/ws")).toBe(false);
  });

  it("draws each frame it is handed at the frame's time, after the header", () => {
    const headers: Header[] = [];
    const drawn: [Frame, number][] = [];
    const classes: string[] = [];
    const api = filmApi(
      { header: (h) => headers.push(h), draw: (f, t) => drawn.push([f, t]), banner: () => null },
      { classList: { add: (c: string) => classes.push(c) } as unknown as DOMTokenList },
    );
    expect(classes).toEqual(["film"]);
    api.message(b64(1, new TextEncoder().encode(fixtureText("world-header.json"))));
    expect(headers.length).toBe(1);
    const r = api.message(b64(2, fixtureBytes("world-step30.bin")));
    expect(r).toEqual({ drawn: 1, banner: null });
    expect(drawn[0][1]).toBe(drawn[0][0].time);
    expect(drawn[0][0].step).toBe(30);
    expect(() => api.message(b64(3, new TextEncoder().encode("{}")))).toThrow(/film mode/);
  });
});
