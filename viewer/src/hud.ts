// The HUD: the red banner (errors from the server, the protocol and the page itself), the
// readouts (scene name, fish count, steps per second, simulated time, the event ticker) and
// the run's controls (pause, step, speed, the replay scrubber).

import type { Ui } from "./dom";
import { send } from "./connection";
import type { LifeEntry } from "./frame";
import type { Frame, Header, Status } from "./protocol";
import type { SceneInfo } from "./scene";
import { isReplay, type PageState } from "./state";
import { eventText } from "./ticker";

/** Lines the ticker shows at most. */
export const TICKER_LINES = 8;

/** The ticker's new lines for a frame's events, oldest first: [event type, text]. */
export function tickerLines(f: Frame): [string, string][] {
  const lines: [string, string][] = [];
  for (const e of f.events) {
    const t = eventText(e);
    if (t) lines.push([e.type, `${f.time.toFixed(1)} s  ${t}`]);
  }
  for (const e of f.life ?? []) {
    const t = lifeNews(e);
    if (t) lines.push([e.type, `${f.time.toFixed(1)} s  ${t}`]);
  }
  return lines.slice(-TICKER_LINES);
}

/** The ticker's words for a life entry: a hatching (a founder's entry is not news), a death by starvation. */
export function lifeNews(e: LifeEntry): string | null {
  if (e.type === "Born" && e.parents) {
    const who = e.fish === null ? `#${e.serial}` : `fish ${e.fish} (#${e.serial})`;
    return `${who} hatched: generation ${e.generation}, child of #${e.parents[0]} and #${e.parents[1]}`;
  }
  if (e.type === "Died" && e.death === "starved") return `#${e.serial} starved`;
  return null;
}

/** The HUD's life line from a census: fishes of the life alive, larvae among them, the highest generation. */
export function censusText(c: { alive: number; larvae: number; maxGeneration: number }): string {
  return `${c.alive} in the life · ${c.larvae} larvae · generation ≤ ${c.maxGeneration}`;
}

export function createHud(state: PageState, ui: Ui) {
  const { banner } = ui;

  /** Shows `text`; a sticky banner (a lost connection, a protocol mismatch) stays until cleared. */
  function showBanner(text: string, sticky: boolean): void {
    if (state.banner.sticky && !sticky) return;
    banner.textContent = text;
    banner.hidden = false;
    state.banner.sticky = sticky;
    window.clearTimeout(state.banner.timer);
    if (!sticky) state.banner.timer = window.setTimeout(() => (banner.hidden = true), 8000);
  }

  function clearBanner(): void {
    state.banner.sticky = false;
    banner.hidden = true;
    banner.textContent = "";
  }

  function showTitle(info: SceneInfo, h: Header): void {
    ui.title.textContent = info.name ? `Shoal · ${info.name}` : "Shoal";
    ui.title.title = `${h.software || "shoal"}, seed ${h.seed}, dt ${h.dt.toPrecision(4)} s`;
  }

  function showStatus(s: Status): void {
    state.status = s;
    state.paused = s.paused;
    ui.pause.textContent = state.paused ? "Play" : "Pause";
    ui.steps.textContent = String(Math.round(s.steps_per_s));
    if (s.fish !== null && !state.frame) ui.fish.textContent = String(s.fish);
    const speed = String(s.speed);
    if (document.activeElement !== ui.speed && [...ui.speed.options].some((o) => o.value === speed)) ui.speed.value = speed;
    const replay = s.mode === "replay";
    ui.replay.hidden = !replay;
    ui.step.title = replay ? "Next frame (.)" : "One step (.)";
    if (replay) {
      ui.scrubber.max = String(Math.max(0, s.frames - 1));
      ui.frameTotal.textContent = String(s.frames);
      state.replay.index.status(s.frame, s.time, s.frames);
      if (!state.replay.scrubbing) showReplayFrame();
    }
  }

  function showReplayFrame(): void {
    if (state.replay.scrubbing) return;
    ui.frameLabel.textContent = String(state.replay.index.current);
    ui.scrubber.value = String(state.replay.index.current);
  }

  function showEvents(f: Frame): void {
    for (const e of f.life ?? []) {
      if (e.type === "Census") {
        ui.hudLife.textContent = censusText(e);
        ui.hudLife.hidden = false;
      }
    }
    const lines = tickerLines(f);
    if (lines.length === 0) return;
    for (const [type, text] of lines) {
      const li = document.createElement("li");
      li.dataset.type = type;
      li.textContent = text;
      ui.events.prepend(li);
    }
    while (ui.events.children.length > TICKER_LINES) ui.events.lastElementChild?.remove();
  }

  /** The readouts of the frame just drawn. */
  function showFrame(f: Frame): void {
    ui.fish.textContent = String(f.fishes.length);
    ui.time.textContent = f.time.toFixed(1);
    if (isReplay(state)) showReplayFrame();
  }

  function togglePause(): void {
    state.paused = !state.paused;
    send(state, { cmd: state.paused ? "pause" : "play" });
    ui.pause.textContent = state.paused ? "Play" : "Pause";
  }

  function seek(target: number): void {
    state.replay.index.seek(target);
    send(state, { cmd: "seek", frame: target });
  }

  /** Listens to the pause, step and speed controls and the replay scrubber. */
  function bindControls(): void {
    ui.pause.addEventListener("click", togglePause);
    ui.step.addEventListener("click", () => {
      if (!state.paused) togglePause();
      send(state, { cmd: "step" });
    });
    ui.speed.addEventListener("change", () => send(state, { cmd: "speed", value: Number(ui.speed.value) }));
    const replay = state.replay;
    ui.scrubber.addEventListener("input", () => {
      replay.scrubbing = true;
      ui.frameLabel.textContent = ui.scrubber.value;
      // At most one seek every 50 ms while dragging.
      if (replay.seekTimer === undefined) {
        replay.seekTimer = window.setTimeout(() => {
          replay.seekTimer = undefined;
          seek(Number(ui.scrubber.value));
        }, 50);
      }
    });
    ui.scrubber.addEventListener("change", () => {
      window.clearTimeout(replay.seekTimer);
      replay.seekTimer = undefined;
      seek(Number(ui.scrubber.value));
      replay.scrubbing = false;
      showReplayFrame();
    });
  }

  return { showBanner, clearBanner, showTitle, showStatus, showEvents, showFrame, togglePause, bindControls };
}

export type Hud = ReturnType<typeof createHud>;
