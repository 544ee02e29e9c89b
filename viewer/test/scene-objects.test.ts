import { describe, expect, it } from "vitest";
import { BufferAttribute, Raycaster, Vector3 } from "three";
import { fromThree, toThree } from "../src/coords";
import { Plants } from "../src/environment";
import { FishSchool } from "../src/fishes";
import { decodeFrame, FISH_NODES, parseHeader } from "../src/protocol";
import { SPRINGS } from "../src/topology";
import { fixtureBytes, fixtureText } from "./fixtures";

const header = parseHeader(fixtureText("world-header.json"));
const frame = decodeFrame(fixtureBytes("world-step30.bin"));

describe("coordinates", () => {
  it("z up becomes y up by a rotation, and back", () => {
    const v = toThree(1, 2, 3);
    expect([v.x, v.y, v.z]).toEqual([1, 3, -2]);
    expect(fromThree(v)).toEqual([1, 2, 3]);
    // A rotation keeps handedness: x × y = z in both.
    const x = toThree(1, 0, 0);
    const y = toThree(0, 1, 0);
    const z = toThree(0, 0, 1);
    expect(new Vector3().crossVectors(x, y).distanceTo(z)).toBe(0);
  });
});

describe("the fishes of a frame", () => {
  const school = new FishSchool();
  school.setWireframe(true);
  school.update(frame, header);

  it("a ray through a fish's centre picks that fish", () => {
    for (const f of frame.fishes) {
      const pose = school.poseOf(f.id);
      expect(pose).not.toBeNull();
      const centre = pose!.centre;
      // From 1 m off to the fish's side, aimed at its centre (the mean of its nodes).
      const side = new Vector3().crossVectors(pose!.forward, pose!.up).normalize();
      const eye = centre.clone().addScaledVector(side, 1);
      const ray = new Raycaster(eye, centre.clone().sub(eye).normalize());
      expect(school.pick(ray), `fish ${f.id}`).toBe(f.id);
    }
  });

  it("a ray that misses every fish picks none", () => {
    const ray = new Raycaster(toThree(-5, -5, -5), new Vector3(0, -1, 0));
    expect(school.pick(ray)).toBeNull();
  });

  it("the pose is the frame's: centre the mean of the nodes, forward towards the snout", () => {
    const f = frame.fishes[0];
    const mean = [0, 1, 2].map((c) => {
      let s = 0;
      for (let i = 0; i < FISH_NODES; i++) s += f.nodes[3 * i + c];
      return s / FISH_NODES;
    });
    const pose = school.poseOf(f.id)!;
    const back = fromThree(pose.centre);
    back.forEach((c, k) => expect(c).toBeCloseTo(mean[k], 5));
    const toSnout = toThree(f.nodes[0], f.nodes[1], f.nodes[2]).sub(pose.centre).normalize();
    expect(pose.forward.dot(toSnout)).toBeGreaterThan(0.95);
    expect(Math.abs(pose.forward.dot(pose.up))).toBeLessThan(1e-6);
  });

  it("the springs wireframe joins the nodes of each spring", () => {
    const w = school.wire.geometry.getAttribute("position") as BufferAttribute;
    expect(school.wire.geometry.drawRange.count).toBe(2 * SPRINGS.length * frame.fishes.length);
    const f = frame.fishes[1];
    SPRINGS.forEach((s, k) => {
      const o = 2 * (SPRINGS.length * 1 + k);
      const a = toThree(f.nodes[3 * s.a], f.nodes[3 * s.a + 1], f.nodes[3 * s.a + 2]);
      const b = toThree(f.nodes[3 * s.b], f.nodes[3 * s.b + 1], f.nodes[3 * s.b + 2]);
      expect(new Vector3().fromBufferAttribute(w, o).distanceTo(a)).toBeLessThan(1e-6);
      expect(new Vector3().fromBufferAttribute(w, o + 1).distanceTo(b)).toBeLessThan(1e-6);
    });
  });
});

describe("plants", () => {
  it("each blade is a ribbon whose middle runs through its nodes", () => {
    const plants = new Plants();
    plants.update(frame);
    const g = plants.mesh.geometry;
    const p = g.getAttribute("position") as BufferAttribute;
    expect(g.drawRange.count).toBeGreaterThan(0);
    // Blades are laid out in order, 2 vertices a station, 3 stations a segment.
    let v = 0;
    for (const plant of frame.plants) {
      const n = plant.nodes.length / 3;
      const stations = (n - 1) * 3 + 1;
      for (let i = 0; i < n; i++) {
        const s = 3 * i;
        const mid = new Vector3().fromBufferAttribute(p, v + 2 * s).add(new Vector3().fromBufferAttribute(p, v + 2 * s + 1)).multiplyScalar(0.5);
        const node = toThree(plant.nodes[3 * i], plant.nodes[3 * i + 1], plant.nodes[3 * i + 2]);
        expect(mid.distanceTo(node)).toBeLessThan(1e-6);
      }
      v += 2 * stations;
    }
  });
});

describe("a fish with a non-finite node", () => {
  it("is left out, and the others are still drawn and picked", () => {
    const f = decodeFrame(fixtureBytes("world-step30.bin"));
    f.fishes[2].nodes[10] = NaN;
    const school = new FishSchool();
    school.update(f, header);
    expect(school.poseOf(f.fishes[2].id)).toBeNull();
    expect(school.allPoses().length).toBe(f.fishes.length - 1);
    const pose = school.poseOf(f.fishes[3].id)!;
    const side = new Vector3().crossVectors(pose.forward, pose.up).normalize();
    const eye = pose.centre.clone().addScaledVector(side, 1);
    expect(school.pick(new Raycaster(eye, pose.centre.clone().sub(eye).normalize()))).toBe(f.fishes[3].id);
  });
});
