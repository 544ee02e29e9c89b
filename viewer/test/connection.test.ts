import { describe, expect, it } from "vitest";
import { handleMessage, offeredProtocol, wsUrl, type MessageHandlers } from "../src/connection";
import { MSG_FRAME, MSG_HEADER, PROTOCOL, type Frame, type Header, type Inspect, type Status } from "../src/protocol";
import { createPageState } from "../src/state";
import { fixtureBytes, fixtureText } from "./fixtures";

function message(type: number, body: Uint8Array): ArrayBuffer {
  const b = new Uint8Array(body.length + 1);
  b[0] = type;
  b.set(body, 1);
  return b.buffer;
}

/** Handlers and a banner that remember what they were given. */
function recorder() {
  const got = { header: [] as Header[], frame: [] as Frame[], status: [] as Status[], inspect: [] as Inspect[] };
  const banners: [string, boolean][] = [];
  let cleared = 0;
  const on: MessageHandlers = {
    header: (h) => got.header.push(h),
    frame: (f) => got.frame.push(f),
    status: (s) => got.status.push(s),
    inspect: (i) => got.inspect.push(i),
  };
  const banner = {
    showBanner: (text: string, sticky: boolean) => banners.push([text, sticky]),
    clearBanner: () => cleared++,
  };
  return { got, banners, on, banner, cleared: () => cleared };
}

describe("where the page connects", () => {
  it("to /ws on its own origin, wss from an https page", () => {
    expect(wsUrl({ search: "", protocol: "http:", host: "127.0.0.1:8080" })).toBe("ws://127.0.0.1:8080/ws");
    expect(wsUrl({ search: "", protocol: "https:", host: "example.test" })).toBe("wss://example.test/ws");
  });

  it("passes the page's ?token= on to the WebSocket", () => {
    const where = { search: "?token=0123abcd", protocol: "http:", host: "10.0.0.2:8080" };
    expect(wsUrl(where)).toBe("ws://10.0.0.2:8080/ws?token=0123abcd");
    expect(wsUrl({ search: "?token=", protocol: "http:", host: "h" })).toBe("ws://h/ws");
  });

  it("?ws= and ?protocol= replace the address and the subprotocol", () => {
    const where = { search: "?ws=ws://127.0.0.1:9/ws&protocol=shoal.v0", protocol: "http:", host: "h" };
    expect(wsUrl(where)).toBe("ws://127.0.0.1:9/ws");
    expect(offeredProtocol(where)).toBe("shoal.v0");
    expect(offeredProtocol({ search: "" })).toBe(PROTOCOL);
  });
});

describe("the dispatch of messages", () => {
  it("queues a frame to be drawn and counts it, after its handler saw it", () => {
    const state = createPageState(0);
    const r = recorder();
    handleMessage(state, message(MSG_FRAME, fixtureBytes("world-step0.bin")), r.on, r.banner);
    handleMessage(state, message(MSG_FRAME, fixtureBytes("world-step30.bin")), r.on, r.banner);
    expect(state.stats.frameCount).toBe(2);
    expect(r.got.frame.length).toBe(2);
    // The newer frame replaces the one not drawn yet.
    expect(state.pendingFrame).toBe(r.got.frame[1]);
    expect(state.pendingFrame!.time).toBeGreaterThan(r.got.frame[0].time);
    expect(state.pendingMs).toBeGreaterThan(0);
    expect(r.banners).toEqual([]);
  });

  it("hands a header, a status and an inspect message to their handlers", () => {
    const state = createPageState(0);
    const r = recorder();
    handleMessage(state, message(MSG_HEADER, new TextEncoder().encode(fixtureText("world-header.json"))), r.on, r.banner);
    handleMessage(state, message(3, new TextEncoder().encode('{"paused":true,"steps_per_s":120}')), r.on, r.banner);
    handleMessage(state, message(4, new TextEncoder().encode('{"fish":7,"male":true}')), r.on, r.banner);
    handleMessage(state, message(99, new Uint8Array([1, 2])), r.on, r.banner); // unknown: ignored
    expect(r.got.header.length).toBe(1);
    expect(r.got.status.map((s) => [s.paused, s.steps_per_s])).toEqual([[true, 120]]);
    expect(r.got.inspect.map((i) => [i.fish, i.male])).toEqual([[7, true]]);
    expect(r.banners).toEqual([]);
    expect(state.stats.frameCount).toBe(0);
  });

  it("a protocol mismatch is fatal and sticky; another error passes", () => {
    const state = createPageState(0);
    const r = recorder();
    handleMessage(state, '{"error":"no such habit"}', r.on, r.banner);
    expect(state.connection.fatal).toBe(false);
    handleMessage(state, '{"error":"Protocol mismatch: this server speaks shoal.v1"}', r.on, r.banner);
    expect(state.connection.fatal).toBe(true);
    expect(r.banners).toEqual([
      ["no such habit", false],
      ["Protocol mismatch: this server speaks shoal.v1", true],
    ]);
  });

  it("a malformed message goes to the banner and is not thrown", () => {
    const state = createPageState(0);
    const r = recorder();
    expect(() => handleMessage(state, message(MSG_FRAME, new Uint8Array([1, 2, 3])), r.on, r.banner)).not.toThrow();
    expect(() => handleMessage(state, "not json", r.on, r.banner)).not.toThrow();
    expect(r.banners.length).toBe(2);
    expect(r.banners.every(([, sticky]) => !sticky)).toBe(true);
    expect(r.banners[1][0]).toMatch(/unexpected text message/);
    expect(state.pendingFrame).toBeNull();
    expect(state.stats.frameCount).toBe(0);
  });

  it("a header after a lost connection clears its banner, but not a protocol mismatch's", () => {
    const header = message(MSG_HEADER, new TextEncoder().encode(fixtureText("world-header.json")));
    const state = createPageState(0);
    const r = recorder();
    handleMessage(state, header, r.on, r.banner);
    expect(r.cleared()).toBe(0); // nothing sticky shown
    state.banner.sticky = true; // "disconnected from the server; reconnecting…"
    handleMessage(state, header, r.on, r.banner);
    expect(r.cleared()).toBe(1);
    state.connection.fatal = true;
    handleMessage(state, header, r.on, r.banner);
    expect(r.cleared()).toBe(1);
    expect(r.got.header.length).toBe(3);
  });
});
