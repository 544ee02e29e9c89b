// The page of `shoal view`: connects to the server's WebSocket (subprotocol shoal.v1),
// draws each frame with three.js, and sends the user's commands back. The DOM ids and
// `window.shoal` are the contract browser tests rely on (docs/viewer-page.md).
//
// This file only wires the modules together: the page's state is the one object of
// state.ts, and connection, hud, inspector, cameras, capture and world do the work.

import "./style.css";
import { createCameras } from "./cameras";
import { createCapture } from "./capture";
import { connect, type MessageHandlers } from "./connection";
import { findUi, shortcutFor, type Shortcut } from "./dom";
import { createHud } from "./hud";
import { filmApi, isFilm, type FilmApi } from "./film";
import { createInspector } from "./inspector";
import type { Frame, Header } from "./protocol";
import { readScene } from "./scene";
import { createPageState, DrawPacer, isReplay, meanFrameMs, recordDrawnFrame } from "./state";
import { createWorld } from "./world";

const ui = findUi();
const state = createPageState(performance.now());
const hud = createHud(state, ui);
const world = createWorld(state, ui, hud.showBanner);
// The orbit's listeners on the canvas come before the inspector's, which pick on a click.
const cameras = createCameras(state, ui, world.camera, world.fishes, (id) => inspector.pickFish(id));
const inspector = createInspector(state, ui, world, cameras.setFollow);
const capture = createCapture(state, ui, hud.showBanner);

// ---------------------------------------------------------------------------------------
// Messages

function onHeader(h: Header): void {
  state.header = h;
  const info = readScene(h.scene, h.scene_format);
  if (info.error) hud.showBanner(`${info.error}; the seabed and rocks are not drawn`, false);
  hud.showTitle(info, h);
  world.showScene(info);
  cameras.showScene(info, h.scene);
  inspector.askAgain();
}

const handlers: MessageHandlers = {
  header: onHeader,
  frame: (f) => {
    if (isReplay(state)) state.replay.index.frame(f.time);
    hud.showEvents(f);
  },
  status: (s) => {
    hud.showStatus(s);
    inspector.showMode();
  },
  inspect: inspector.showInspect,
};

// ---------------------------------------------------------------------------------------
// Controls

hud.bindControls();
inspector.bind();
ui.wireframe.addEventListener("click", world.toggleWireframe);
ui.follow.addEventListener("click", cameras.toggleFollow);
ui.sceneCamera.addEventListener("click", cameras.toggleScripted);
ui.capture.addEventListener("click", capture.toggleCapture);

const shortcuts: Record<Shortcut, () => void> = {
  pause: hud.togglePause,
  step: () => ui.step.click(),
  wireframe: world.toggleWireframe,
  follow: cameras.toggleFollow,
  sceneCamera: cameras.toggleScripted,
  close: () => inspector.pickFish(null),
};
window.addEventListener("keydown", (e) => {
  if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
  const action = shortcutFor(e.key);
  if (action === null) return;
  if (action === "pause") e.preventDefault();
  shortcuts[action]();
});

// ---------------------------------------------------------------------------------------
// The loop

function applyFrame(f: Frame): void {
  world.applyFrame(f);
  hud.showFrame(f);
  inspector.updateInspector();
}

const pacer = new DrawPacer();

function loop(): void {
  requestAnimationFrame(loop);
  const t0 = performance.now();
  pacer.tick(t0);
  const f = state.pendingFrame;
  if (f) {
    state.pendingFrame = null;
    try {
      applyFrame(f);
    } catch (e) {
      hud.showBanner(`could not draw the frame: ${(e as Error).message}`, false);
    }
  }
  try {
    cameras.followFish();
    inspector.updateOverlays();
    cameras.drive();
    if (pacer.due(t0, f !== null, world.cameraMoved())) world.render(cameras.distanceToTarget());
  } catch (e) {
    hud.showBanner(`rendering failed: ${(e as Error).message}`, false);
  }
  if (f) {
    recordDrawnFrame(state.stats, state.pendingMs + performance.now() - t0);
    state.pendingMs = 0;
  }
}

// ---------------------------------------------------------------------------------------
// Test hooks

const stats = state.stats;
const api = {
  pickFish: (id: number) => inspector.pickFish(id),
  fishScreenPosition: world.fishScreenPosition,
  /** Frame messages received and decoded. */
  get frameCount() {
    return stats.frameCount;
  },
  /** Frames drawn (a frame that arrives before the last was drawn replaces it). */
  get renderedFrames() {
    return stats.renderedFrames;
  },
  /** JS time spent decoding, applying and rendering the last drawn frame, ms. */
  get lastFrameMs() {
    return stats.lastFrameMs;
  },
  get meanFrameMs() {
    return meanFrameMs(stats);
  },
  /** Fishes in the frame on screen, and how many of them are drawn near (full skin). */
  get drawnFishes() {
    return world.fishes.drawnCounts();
  },
  get selected() {
    return state.pick.selected;
  },
  get webgl() {
    return world.webgl;
  },
  /** Whether the scene's scripted camera drives the view. */
  get cameraScripted() {
    return state.view.scripted;
  },
};
declare global {
  interface Window {
    shoal: typeof api;
    shoalFilm?: FilmApi;
  }
}
window.shoal = api;

if (isFilm(location.search)) {
  // `shoal render`: no server and no loop; each frame is drawn when the film asks (film.ts).
  world.drawEveryFishNear();
  window.shoalFilm = filmApi({
    header: onHeader,
    draw: (f, time) => {
      applyFrame(f);
      cameras.drive();
      world.render(cameras.distanceToTarget(), time);
    },
    banner: () => (ui.banner.hidden ? null : ui.banner.textContent),
  });
} else {
  connect(state, handlers, hud);
  loop();
}
