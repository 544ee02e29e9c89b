// Film mode (`?film`): the page as `shoal render` drives it, with no server. Instead of a
// WebSocket and an animation loop, `window.shoalFilm` takes the same binary messages the
// server sends (a header, then frames) and draws each frame when told, at the frame's own
// simulated time: the scene's scripted camera and the caustics follow that time, never the
// wall clock, so a film is the same however slowly the machine draws it. The panels are
// hidden, leaving the view alone on the page.

import { decodeMessage } from "./protocol";

export function isFilm(search: string): boolean {
  return new URLSearchParams(search).has("film");
}

/** What film mode needs from the page. */
export interface FilmHooks {
  header(h: import("./protocol").Header): void;
  /** Applies a frame and draws it at `time` (seconds). */
  draw(f: import("./protocol").Frame, time: number): void;
  /** The banner's text, if the page has shown one (an error). */
  banner(): string | null;
}

function bytes(b64: string): Uint8Array {
  const s = atob(b64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}

/** The film API; `body` (the page's) gets the `film` class that hides the panels. */
export function filmApi(hooks: FilmHooks, body: Pick<HTMLElement, "classList"> = document.body) {
  body.classList.add("film");
  let drawn = 0;
  return {
    /** A base64 message of the server's protocol: type 1 (header) or 2 (frame, drawn at once). */
    message(b64: string): { drawn: number; banner: string | null } {
      const m = decodeMessage(bytes(b64));
      if (m.type === "header") hooks.header(m.header);
      else if (m.type === "frame") {
        hooks.draw(m.frame, m.frame.time);
        drawn++;
      } else throw new Error(`film mode takes header and frame messages, not ${m.type}`);
      return { drawn, banner: hooks.banner() };
    },
  };
}

export type FilmApi = ReturnType<typeof filmApi>;
