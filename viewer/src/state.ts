// Everything the page changes while it runs, in one object: main.ts creates it once and hands
// it to the modules (connection, hud, inspector, cameras, capture, world), which keep no
// state of their own. What each part means is said where it is used.

import type { Group } from "three";
import type { CameraScript } from "./camera";
import type { Frame, Header, Inspect, Status } from "./protocol";
import { ReplayIndex } from "./replay";
import { DEFAULT_SCENE, type SceneInfo } from "./scene";

export interface FrameStats {
  /** Frame messages received and decoded. */
  frameCount: number;
  /** Frames drawn (a frame that arrives before the last was drawn replaces it). */
  renderedFrames: number;
  /** JS time spent decoding, applying and rendering the last drawn frame, ms. */
  lastFrameMs: number;
  totalMs: number;
}

export interface PageState {
  /** The run's header, the last status and the frame on screen. */
  header: Header | null;
  status: Status | null;
  frame: Frame | null;
  /** The newest frame received and not drawn yet, and the JS time spent on it so far, ms. */
  pendingFrame: Frame | null;
  pendingMs: number;
  stats: FrameStats;
  /** As the page last set or heard it: the pause button's state. */
  paused: boolean;
  /** The springs (wireframe) view. */
  wireframe: boolean;
  connection: {
    ws: WebSocket | null;
    /** The wait before the next reconnection, ms (doubles up to 5 s; 500 ms once open). */
    retryMs: number;
    /** A protocol mismatch: the page does not reconnect. */
    fatal: boolean;
  };
  banner: {
    /** The timer that hides a passing banner. */
    timer: number | undefined;
    /** A sticky banner (a lost connection, a protocol mismatch) stays until cleared. */
    sticky: boolean;
  };
  scene: {
    info: SceneInfo;
    /** The seabed, rocks and tank drawn from `info`, replaced with every header. */
    staticGroup: Group | null;
    /** The scene text of the last header, to tell a new scene from the same one resent. */
    lastText: string | null;
  };
  /** The picked fish and what the server said of it. */
  pick: {
    selected: number | null;
    inspect: Inspect | null;
    /** The fish whose habits the controls were set from, and its box when picked. */
    habitsShownFor: number | null;
    baseBox: [number, number, number] | null;
    /** Where a pointer went down on the canvas (a click picks; a drag orbits). */
    downAt: [number, number] | null;
  };
  view: {
    following: boolean;
    /** Whether the scene's scripted camera drives the view (and its script, when it has one). */
    scripted: boolean;
    script: CameraScript | null;
    /** When the follow camera last eased, ms (performance.now). */
    lastFollow: number;
    /** Between the orbit's start and end events: the user is orbiting, zooming or panning. */
    orbiting: boolean;
  };
  replay: {
    index: ReplayIndex;
    /** The scrubber is being dragged: its label shows where it is, not the frame on screen. */
    scrubbing: boolean;
    /** The throttled seek while dragging. */
    seekTimer: number | undefined;
  };
  capture: {
    recorder: MediaRecorder | null;
    chunks: Blob[];
  };
}

/** The state of a page that has heard nothing from the server yet; `now` in ms. */
export function createPageState(now: number): PageState {
  return {
    header: null,
    status: null,
    frame: null,
    pendingFrame: null,
    pendingMs: 0,
    stats: { frameCount: 0, renderedFrames: 0, lastFrameMs: 0, totalMs: 0 },
    paused: false,
    wireframe: false,
    connection: { ws: null, retryMs: 500, fatal: false },
    banner: { timer: undefined, sticky: false },
    scene: { info: DEFAULT_SCENE, staticGroup: null, lastText: null },
    pick: { selected: null, inspect: null, habitsShownFor: null, baseBox: null, downAt: null },
    view: { following: false, scripted: false, script: null, lastFollow: now, orbiting: false },
    replay: { index: new ReplayIndex(), scrubbing: false, seekTimer: undefined },
    capture: { recorder: null, chunks: [] },
  };
}

/** Whether the run on the page is a replay (as the last status said). */
export function isReplay(state: PageState): boolean {
  return state.status?.mode === "replay";
}

/** Counts a drawn frame that took `ms` of JS time. */
export function recordDrawnFrame(stats: FrameStats, ms: number): void {
  stats.lastFrameMs = ms;
  stats.totalMs += ms;
  stats.renderedFrames++;
}

/**
 * Drawing on demand when drawing is slow. Every animation frame redraws the scene (the
 * caustics move, the camera eases), but where a draw takes long (software WebGL, a crowd) a
 * redraw with nothing new keeps the page's thread waiting on the renderer, and the frames the
 * server sends then arrive only slowly (their bytes are read on the same thread): 10,000
 * fishes on software WebGL were drawn once in 20 s. So when the animation frames come more
 * than `slowMs` apart (a running mean), the scene is redrawn only for a new frame, a moved
 * camera, or once every `idleMs`.
 */
export class DrawPacer {
  /** The running mean of the time between animation frames, ms (0 before two). */
  interval = 0;
  private last = 0;
  private drawn = -Infinity;
  constructor(
    readonly slowMs = 100,
    readonly idleMs = 1000,
  ) {}

  /** An animation frame at `now`, ms. */
  tick(now: number): void {
    if (this.last > 0) this.interval = this.interval === 0 ? now - this.last : 0.8 * this.interval + 0.2 * (now - this.last);
    this.last = now;
  }

  /** Whether to draw at `now`, given a new frame or a moved camera; if so, it is drawn. */
  due(now: number, newFrame: boolean, cameraMoved: boolean): boolean {
    const draw = newFrame || cameraMoved || this.interval < this.slowMs || now - this.drawn >= this.idleMs;
    if (draw) this.drawn = now;
    return draw;
  }
}

/** The mean JS time per drawn frame, ms (0 before the first). */
export function meanFrameMs(stats: FrameStats): number {
  return stats.renderedFrames ? stats.totalMs / stats.renderedFrames : 0;
}

/**
 * A fish's body length, m: the inspected fish's from the server, else its species' from the
 * header, else 0.3.
 */
export function bodyLength(state: PageState, species: number): number {
  return state.pick.inspect?.body_length ?? state.header?.species[species]?.body_length ?? 0.3;
}
