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
