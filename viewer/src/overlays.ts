// What the page draws over the picked fish: a pin above it, a line from its snout to its
// target (yellow: a point or food, red: a fish), its view volume and its collision box.

import {
  BoxGeometry,
  BufferAttribute,
  BufferGeometry,
  ConeGeometry,
  DoubleSide,
  EdgesGeometry,
  Line,
  LineBasicMaterial,
  LineSegments,
  Matrix4,
  Mesh,
  MeshBasicMaterial,
  SphereGeometry,
  Vector3,
  type Scene,
} from "three";
import { toThree } from "./coords";
import { basis } from "./environment";
import type { FishPose } from "./fishes";
import type { Inspect } from "./protocol";

/** Colors of the target line: a point or food, and a fish. */
export const TARGET_COLOR = 0xffe060;
export const TARGET_FISH_COLOR = 0xff6050;

/** Which overlays the user asked for (the inspector's checkboxes). */
export interface OverlayChoice {
  view: boolean;
  box: boolean;
}

/** Creates the overlays, hidden, in `scene`. */
export function createOverlays(scene: Scene) {
  const targetLine = new Line(
    new BufferGeometry().setAttribute("position", new BufferAttribute(new Float32Array(6), 3)),
    new LineBasicMaterial({ color: TARGET_COLOR, depthTest: false, transparent: true }),
  );
  targetLine.frustumCulled = false;
  targetLine.renderOrder = 11;
  targetLine.visible = false;
  const viewVolume = new Mesh(
    new SphereGeometry(1, 32, 16, 0, Math.PI * 2, 0, (150 * Math.PI) / 180),
    new MeshBasicMaterial({ color: 0x80e0ff, transparent: true, opacity: 0.08, side: DoubleSide, depthWrite: false, fog: false }),
  );
  // Its rim and a few meridians, so the blind cone behind reads at a glance.
  viewVolume.add(
    new LineSegments(
      new EdgesGeometry(new SphereGeometry(1, 8, 6, 0, Math.PI * 2, 0, (150 * Math.PI) / 180), 1),
      new LineBasicMaterial({ color: 0x80e0ff, transparent: true, opacity: 0.35, fog: false }),
    ),
  );
  viewVolume.visible = false;
  const collisionBox = new LineSegments(new EdgesGeometry(new BoxGeometry(2, 2, 2)), new LineBasicMaterial({ color: 0xff9050 }));
  collisionBox.visible = false;
  // A pin above the picked fish, pointing down at it.
  const marker = new Mesh(new ConeGeometry(0.15, 0.4, 12).rotateX(Math.PI).translate(0, 1.4, 0), new MeshBasicMaterial({ color: 0xffffff, transparent: true, opacity: 0.7 }));
  marker.visible = false;
  scene.add(targetLine, viewVolume, collisionBox, marker);

  /**
   * Places the overlays on the picked fish at `pose` (null: none is picked or it is gone,
   * and they are hidden), from what the server said of it and its body length `bl`, m.
   */
  function place(pose: FishPose | null, inspect: Inspect | null, bl: number, show: OverlayChoice): void {
    marker.visible = pose !== null;
    if (!pose) {
      targetLine.visible = viewVolume.visible = collisionBox.visible = false;
      return;
    }
    marker.position.copy(pose.centre);
    marker.scale.setScalar(0.4 * bl);
    const target = inspect?.target;
    targetLine.visible = !!target;
    if (target) {
      const a = targetLine.geometry.getAttribute("position") as BufferAttribute;
      a.setXYZ(0, pose.snout.x, pose.snout.y, pose.snout.z);
      const t = toThree(...target);
      a.setXYZ(1, t.x, t.y, t.z);
      a.needsUpdate = true;
      (targetLine.material as LineBasicMaterial).color.setHex(inspect?.target_kind === "fish" ? TARGET_FISH_COLOR : TARGET_COLOR);
    }
    const view = inspect?.view;
    viewVolume.visible = show.view && !!view;
    if (view) {
      // The sphere's pole is +y; turn it to the heading. The blind cone behind is 360° − angle.
      viewVolume.position.copy(pose.snout);
      viewVolume.quaternion.setFromUnitVectors(new Vector3(0, 1, 0), pose.forward);
      viewVolume.scale.setScalar(view.range);
      const half = (Math.min(360, view.angle_deg) / 2) * (Math.PI / 180);
      const g = viewVolume.geometry as SphereGeometry;
      if (Math.abs(g.parameters.thetaLength - half) > 1e-6) {
        viewVolume.geometry.dispose();
        viewVolume.geometry = new SphereGeometry(1, 32, 16, 0, Math.PI * 2, 0, half);
        const edges = viewVolume.children[0] as LineSegments;
        edges.geometry.dispose();
        edges.geometry = new EdgesGeometry(new SphereGeometry(1, 8, 6, 0, Math.PI * 2, 0, half), 1);
      }
    }
    const box = inspect?.habits?.sensitivity_box;
    collisionBox.visible = show.box && !!box;
    if (box) {
      // Half extents forward, sideways, vertical in body lengths, about the body's centre.
      const m = new Matrix4().compose(pose.centre, basis(pose.forward, pose.up), new Vector3(box[0] * bl, box[2] * bl, box[1] * bl));
      collisionBox.matrixAutoUpdate = false;
      collisionBox.matrix.copy(m);
      collisionBox.matrixWorldNeedsUpdate = true;
    }
  }

  return { place, targetLine, viewVolume, collisionBox, marker };
}

export type Overlays = ReturnType<typeof createOverlays>;
