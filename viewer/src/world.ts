// The three.js scene the page draws: the renderer, the static world built from each header's
// scene (water, light, seabed, rocks, tank), and the objects each frame moves (fishes,
// plants, food, the hook).

import {
  ACESFilmicToneMapping,
  Color,
  Group,
  LineSegments,
  MathUtils,
  Mesh,
  PCFShadowMap,
  PerspectiveCamera,
  Quaternion,
  Scene,
  Vector3,
  WebGLRenderer,
} from "three";
import { buildStatic, caustics, FoodParticles, Hook, Plants, setupWater, updateFog } from "./environment";
import { FishSchool, type View } from "./fishes";
import type { Ui } from "./dom";
import type { Frame } from "./protocol";
import { seabedHeight, type SceneInfo } from "./scene";
import type { PageState } from "./state";

/** A WebGL renderer on `canvas`, or null (and the banner says why) where WebGL is not available. */
function makeRenderer(canvas: HTMLCanvasElement, showBanner: (text: string, sticky: boolean) => void): WebGLRenderer | null {
  try {
    const renderer = new WebGLRenderer({ canvas, antialias: true });
    renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    renderer.shadowMap.enabled = true;
    renderer.shadowMap.type = PCFShadowMap;
    renderer.toneMapping = ACESFilmicToneMapping;
    renderer.toneMappingExposure = 1.1;
    return renderer;
  } catch (e) {
    showBanner(`WebGL is not available, so the view cannot be drawn (${(e as Error).message}); the panels still work.`, false);
    return null;
  }
}

/** Frees the geometries and materials of a static world taken out of the scene. */
function dispose(group: Group): void {
  group.traverse((o) => {
    if (o instanceof Mesh || o instanceof LineSegments) {
      o.geometry.dispose();
      for (const m of Array.isArray(o.material) ? o.material : [o.material]) m.dispose();
    }
  });
}

export function createWorld(state: PageState, ui: Ui, showBanner: (text: string, sticky: boolean) => void) {
  const { canvas } = ui;
  const scene = new Scene();
  const camera = new PerspectiveCamera(50, 1, 0.02, 500);
  const renderer = makeRenderer(canvas, showBanner);

  const fishes = new FishSchool();
  const plants = new Plants();
  const dynamic = new Group();
  dynamic.name = "dynamic";
  const food = new FoodParticles(dynamic);
  const hook = new Hook();
  dynamic.add(fishes.mesh, fishes.wire, plants.mesh, hook.group);
  scene.add(dynamic);

  function resize(): void {
    const w = canvas.clientWidth || window.innerWidth;
    const h = canvas.clientHeight || window.innerHeight;
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
    renderer?.setSize(w, h, false);
  }
  window.addEventListener("resize", resize);
  resize();
  // A fresh water scene until the header comes.
  scene.background = new Color(0x0f4f66);

  /** Rebuilds the static world (water, light, seabed, rocks) for a header's scene. */
  function showScene(info: SceneInfo): void {
    state.scene.info = info;
    fishes.resetColors();
    const old = state.scene.staticGroup;
    if (old) {
      scene.remove(old);
      dispose(old);
    }
    for (const c of [...scene.children]) if (c.type.endsWith("Light")) scene.remove(c);
    setupWater(scene, info);
    const group = buildStatic(info, (x, y) => seabedHeight(info, x, y));
    state.scene.staticGroup = group;
    scene.add(group);
  }

  /** Moves the fishes, plants, food and hook to a frame's, which becomes the frame on screen. */
  function applyFrame(f: Frame): void {
    state.frame = f;
    fishes.update(f, state.header, view());
    plants.update(f);
    food.update(f);
    hook.update(f);
  }

  function toggleWireframe(): void {
    state.wireframe = !state.wireframe;
    fishes.setWireframe(state.wireframe);
    ui.wireframe.setAttribute("aria-pressed", String(state.wireframe));
    if (state.frame) fishes.update(state.frame, state.header, view());
  }

  // Which fishes are near is chosen from where the eye is at each frame; when frames stop
  // (paused, a replay's end) and the eye moves, the choice is made again, at most 4 a second.
  const lodEye = new Vector3(Infinity, 0, 0);
  let lodAt = 0;
  // A film draws every fish with its full skin: it is drawn offline, a frame at a time.
  let everyFishNear = false;

  /** Every fish drawn with its full skin from now on, whatever its size on screen (films). */
  function drawEveryFishNear(): void {
    everyFishNear = true;
  }

  /** The eye and the image's scale, for each fish's size on screen; none for a film. */
  function view(): View | undefined {
    if (everyFishNear) return undefined;
    camera.updateMatrixWorld();
    const eye = camera.getWorldPosition(new Vector3());
    lodEye.copy(eye);
    lodAt = performance.now();
    const h = canvas.clientHeight || window.innerHeight;
    return { eye, pixelsPerRadian: h / 2 / Math.tan(MathUtils.degToRad(camera.fov) / 2) };
  }

  /**
   * Draws the scene, the fog measured `cameraToTarget` from the eye; the caustics move with
   * the clock, or with `time` (seconds) where given (film mode: the simulated time).
   */
  function render(cameraToTarget: number, time?: number): void {
    caustics.time.value = time ?? performance.now() / 1000;
    updateFog(scene, cameraToTarget, state.scene.info.visibility);
    if (state.frame && !everyFishNear && performance.now() - lodAt > 250) {
      if (camera.position.distanceTo(lodEye) > 0.02 * Math.max(cameraToTarget, 0.1)) fishes.update(state.frame, state.header, view());
    }
    renderer?.render(scene, camera);
  }

  // The camera of the last draw, to tell whether it has moved since.
  const drawnEye = new Vector3(Infinity, 0, 0);
  const drawnLook = new Quaternion();

  /** Whether the camera moved or turned since the last draw (which then records it). */
  function cameraMoved(): boolean {
    const moved = !camera.position.equals(drawnEye) || !camera.quaternion.equals(drawnLook);
    drawnEye.copy(camera.position);
    drawnLook.copy(camera.quaternion);
    return moved;
  }

  /** Where fish `id`'s centre is on screen, CSS pixels of the viewport; null when off screen or absent. */
  function fishScreenPosition(id: number): { x: number; y: number } | null {
    const pose = fishes.poseOf(id);
    if (!pose) return null;
    camera.updateMatrixWorld();
    const v = pose.centre.clone().project(camera);
    if (v.z < -1 || v.z > 1 || Math.abs(v.x) > 1 || Math.abs(v.y) > 1) return null;
    const r = canvas.getBoundingClientRect();
    return { x: r.left + ((v.x + 1) / 2) * r.width, y: r.top + ((1 - v.y) / 2) * r.height };
  }

  return {
    scene,
    camera,
    fishes,
    webgl: renderer !== null,
    showScene,
    applyFrame,
    toggleWireframe,
    render,
    cameraMoved,
    drawEveryFishNear,
    fishScreenPosition,
  };
}

export type World = ReturnType<typeof createWorld>;
