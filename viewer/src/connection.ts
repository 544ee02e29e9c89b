// The connection to the server: the WebSocket at `/ws` with the subprotocol shoal.v1, its
// reconnection after a loss, the commands sent, and the dispatch of each message received.

import { decodeMessage, encodeCommand, PROTOCOL, type Command, type Frame, type Header, type Inspect, type Status } from "./protocol";
import type { PageState } from "./state";

/** Where the page is, as `location` says it. */
export interface PageLocation {
  search: string;
  protocol: string;
  host: string;
}

/** The subprotocol offered: `?protocol=` replaces it, to see how a mismatch is reported. */
export function offeredProtocol(where: Pick<PageLocation, "search">): string {
  return new URLSearchParams(where.search).get("protocol") || PROTOCOL;
}

/**
 * The server's WebSocket: `?ws=` if given, else `/ws` on the page's own origin. A page opened
 * with `?token=` (a server off loopback prints its URL so) passes the token on, in case the
 * browser keeps no cookie for the server.
 */
export function wsUrl(where: PageLocation): string {
  const params = new URLSearchParams(where.search);
  const q = params.get("ws");
  if (q) return q;
  const token = params.get("token");
  const query = token ? `?token=${encodeURIComponent(token)}` : "";
  return `${where.protocol === "https:" ? "wss" : "ws"}://${where.host}/ws${query}`;
}

/** What the page does with each kind of message. */
export interface MessageHandlers {
  header(h: Header): void;
  /** A frame, before it is queued to be drawn (the ticker, the replay's frame index). */
  frame(f: Frame): void;
  status(s: Status): void;
  inspect(i: Inspect): void;
}

/** The banner, as the connection uses it. */
export interface Banner {
  showBanner(text: string, sticky: boolean): void;
  clearBanner(): void;
}

/**
 * Decodes one message and hands it on. A frame is queued in `state.pendingFrame` for the
 * next animation frame (replacing one not drawn yet), its decoding time added to
 * `state.pendingMs`. Never throws: a ProtocolError names what was malformed, and goes to
 * the banner like anything else that fails here (which is this page's fault).
 */
export function handleMessage(state: PageState, data: ArrayBuffer | string, on: MessageHandlers, banner: Banner): void {
  try {
    dispatch(state, data, on, banner);
  } catch (e) {
    banner.showBanner(`${(e as Error).message}`, false);
  }
}

function dispatch(state: PageState, data: ArrayBuffer | string, on: MessageHandlers, banner: Banner): void {
  const t0 = performance.now();
  const m = decodeMessage(data);
  const conn = state.connection;
  switch (m.type) {
    case "error":
      // A protocol mismatch closes the connection: say so and do not retry.
      if (/protocol mismatch/i.test(m.message)) conn.fatal = true;
      banner.showBanner(m.message, conn.fatal);
      break;
    case "header":
      // A header after a lost connection: it is back.
      if (state.banner.sticky && !conn.fatal) banner.clearBanner();
      on.header(m.header);
      break;
    case "frame":
      state.stats.frameCount++;
      on.frame(m.frame);
      state.pendingFrame = m.frame;
      state.pendingMs += performance.now() - t0;
      break;
    case "status":
      on.status(m.status);
      break;
    case "inspect":
      on.inspect(m.inspect);
      break;
    case "unknown":
      break;
  }
}

/** Sends a command, if the connection is open (a command while it is not is dropped). */
export function send(state: PageState, c: Command): void {
  const ws = state.connection.ws;
  if (ws && ws.readyState === WebSocket.OPEN) ws.send(encodeCommand(c));
}

/** Connects to the server; a lost connection is retried (after 0.5 s, doubling up to 5 s). */
export function connect(state: PageState, on: MessageHandlers, banner: Banner): void {
  const conn = state.connection;
  let sock: WebSocket;
  try {
    sock = new WebSocket(wsUrl(location), [offeredProtocol(location)]);
  } catch (e) {
    banner.showBanner(`cannot connect to the server: ${(e as Error).message}`, true);
    return;
  }
  sock.binaryType = "arraybuffer";
  conn.ws = sock;
  sock.onopen = () => {
    conn.retryMs = 500;
    if (sock.protocol && sock.protocol !== offeredProtocol(location)) {
      banner.showBanner(`protocol mismatch: the server answered ${sock.protocol}, this page speaks ${offeredProtocol(location)}`, true);
    }
  };
  sock.onmessage = (e: MessageEvent) => handleMessage(state, e.data as ArrayBuffer | string, on, banner);
  sock.onclose = () => {
    if (conn.ws !== sock) return;
    conn.ws = null;
    if (conn.fatal) return;
    banner.showBanner("disconnected from the server; reconnecting…", true);
    window.setTimeout(() => connect(state, on, banner), conn.retryMs);
    conn.retryMs = Math.min(conn.retryMs * 2, 5000);
  };
}
