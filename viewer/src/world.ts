// The three.js scene the page draws: the renderer, the static world built from each header's
// scene (water, light, seabed, rocks, tank), and the objects each frame moves (fishes,
// plants, food, the hook).

import {
  ACESFilmicToneMapping,
  Color,
  Group,
  LineSegments,
  Mesh,
  PCFShadowMap,
  PerspectiveCamera,
  Scene,
  WebGLRenderer,
} from "three";
import { buildStatic, caustics, FoodParticles, Hook, Plants, setupWater, updateFog } from "./environment";
import { FishSchool } from "./fishes";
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
    fishes.update(f, state.header);
    plants.update(f);
    food.update(f);
    hook.update(f);
  }

  function toggleWireframe(): void {
    state.wireframe = !state.wireframe;
    fishes.setWireframe(state.wireframe);
    ui.wireframe.setAttribute("aria-pressed", String(state.wireframe));
    if (state.frame) fishes.update(state.frame, state.header);
  }

  /**
   * Draws the scene, the fog measured `cameraToTarget` from the eye; the caustics move with
   * the clock, or with `time` (seconds) where given (film mode: the simulated time).
   */
  function render(cameraToTarget: number, time?: number): void {
    caustics.time.value = time ?? performance.now() / 1000;
    updateFog(scene, cameraToTarget, state.scene.info.visibility);
    renderer?.render(scene, camera);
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
    fishScreenPosition,
  };
}

export type World = ReturnType<typeof createWorld>;
