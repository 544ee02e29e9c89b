// The page's camera and who drives it: the user's orbit (three.js OrbitControls), the follow
// camera that keeps the picked fish in view, and the scene's scripted camera (camera.ts has
// the script and the view it gives at a time).

import { Vector3, type PerspectiveCamera } from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { cameraAt } from "./camera";
import { toThree } from "./coords";
import type { Ui } from "./dom";
import type { FishSchool } from "./fishes";
import type { SceneInfo } from "./scene";
import { bodyLength, type PageState } from "./state";

/** The follow camera's time constant, s: it eases so the body's own wag does not shake the view. */
export const FOLLOW_EASE_S = 0.25;

/**
 * The fraction of the way to the followed fish the camera goes in a step of `dt` seconds,
 * 1 − e^(−dt/τ), so that the easing does not depend on the frame rate.
 */
export function followFraction(dt: number): number {
  return 1 - Math.exp(-dt / FOLLOW_EASE_S);
}

export function createCameras(
  state: PageState,
  ui: Ui,
  camera: PerspectiveCamera,
  fishes: FishSchool,
  pickFish: (id: number) => void,
) {
  const view = state.view;
  const controls = new OrbitControls(camera, ui.canvas);
  controls.enableDamping = true;
  controls.dampingFactor = 0.12;
  const lookAt = new Vector3();

  /** The scene's first keyframe's view, or one in front of the tank. */
  function placeCamera(info: SceneInfo): void {
    const [sx, sy, sz] = info.size;
    if (info.camera) {
      camera.position.copy(toThree(...info.camera.position));
      controls.target.copy(toThree(...info.camera.look_at));
      camera.fov = info.camera.fov_deg;
    } else {
      controls.target.copy(toThree(sx / 2, sy / 2, sz * 0.4));
      const d = Math.max(sx, sy, sz);
      camera.position.copy(toThree(sx / 2 - 0.15 * d, -0.75 * d, sz * 0.4 + 0.35 * d));
      camera.fov = 50;
    }
    camera.near = 0.01;
    camera.far = 10 * Math.max(sx, sy, sz) + 100;
    camera.updateProjectionMatrix();
    controls.update();
  }

  /**
   * A header's scene: the camera goes to its start, and the scene camera is offered when the
   * scene has a script, and on when a scene is first shown (the paper's animations were
   * scripted); the same scene sent again after a reconnection keeps the user's choice.
   */
  function showScene(info: SceneInfo, sceneText: string): void {
    placeCamera(info);
    view.script = info.cameraScript;
    ui.sceneCamera.hidden = view.script === null;
    const newScene = sceneText !== state.scene.lastText;
    state.scene.lastText = sceneText;
    setScripted(view.script !== null && (newScene || view.scripted));
  }

  function setFollow(on: boolean): void {
    const pick = state.pick;
    if (on) setScripted(false);
    if (on && pick.selected === null && state.frame && state.frame.fishes.length > 0) pickFish(state.frame.fishes[0].id);
    view.following = on && pick.selected !== null;
    ui.follow.setAttribute("aria-pressed", String(view.following));
    if (view.following) {
      const pose = fishes.poseOf(pick.selected as number);
      if (pose) {
        const bl = bodyLength(state, pose.species);
        controls.target.copy(pose.centre);
        // Beside, behind and above the fish, to see it swim.
        const side = new Vector3().crossVectors(pose.forward, new Vector3(0, 1, 0)).normalize();
        camera.position.copy(pose.centre).addScaledVector(pose.forward, -2.5 * bl).addScaledVector(side, 3 * bl).add(new Vector3(0, 1.2 * bl, 0));
        controls.update();
      }
    }
  }

  /**
   * Moves the orbit's target and the eye together towards the followed fish, so the user's
   * orbit about it is kept; eased (followFraction) so that the body's own wag does not shake
   * the view.
   */
  function followFish(): void {
    const now = performance.now();
    const dt = Math.min(0.25, (now - view.lastFollow) / 1000);
    view.lastFollow = now;
    if (!view.following || state.pick.selected === null) return;
    const pose = fishes.poseOf(state.pick.selected);
    if (!pose) return;
    const d = pose.centre.clone().sub(controls.target).multiplyScalar(followFraction(dt));
    controls.target.add(d);
    camera.position.add(d);
  }

  /** Turns the scripted camera on (which turns following off) or off; off without a script. */
  function setScripted(on: boolean): void {
    view.scripted = on && view.script !== null;
    ui.sceneCamera.setAttribute("aria-pressed", String(view.scripted));
    if (view.scripted && view.following) setFollow(false);
    if (view.scripted) driveCamera();
  }

  /**
   * Puts the camera where the script has it at the simulated time of the frame on screen
   * (0 before the first frame). The orbit's target goes to the looked-at point, so that the
   * fog is measured from it and an orbit started from here turns about it.
   */
  function driveCamera(): void {
    if (!view.scripted || !view.script) return;
    const v = cameraAt(view.script, state.frame?.time ?? 0);
    toThree(...v.position, camera.position);
    toThree(...v.lookAt, lookAt);
    controls.target.copy(lookAt);
    camera.lookAt(lookAt);
    if (camera.fov !== v.fov) {
      camera.fov = v.fov;
      camera.updateProjectionMatrix();
    }
  }

  /**
   * Each animation frame (after followFish): while the script drives the camera the orbit is
   * left alone, since its update would apply what is left of a damped drag on top of the
   * script's view.
   */
  function drive(): void {
    if (view.scripted) driveCamera();
    else controls.update();
  }

  /** The distance from the eye to the looked-at point (the fog is measured from it). */
  function distanceToTarget(): number {
    return camera.position.distanceTo(controls.target);
  }

  // A user's orbit, zoom or pan (a camera change between the orbit's start and end events,
  // so that a click to pick a fish does not count) hands the view back to the user.
  controls.addEventListener("start", () => (view.orbiting = true));
  controls.addEventListener("end", () => (view.orbiting = false));
  controls.addEventListener("change", () => {
    if (view.orbiting && view.scripted) setScripted(false);
  });

  return {
    showScene,
    setFollow,
    toggleFollow: () => setFollow(!view.following),
    toggleScripted: () => setScripted(!view.scripted),
    followFish,
    drive,
    distanceToTarget,
  };
}

export type Cameras = ReturnType<typeof createCameras>;
