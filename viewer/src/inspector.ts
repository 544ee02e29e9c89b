// The inspector: picking a fish (a click on it, or window.shoal.pickFish), the panel of what
// it is doing from the frames and the server's inspect messages, the overlays drawn over it,
// and its habit controls, each change sent to the server at once.

import { Raycaster, Vector2, type PerspectiveCamera, type Scene } from "three";
import { send } from "./connection";
import type { Ui } from "./dom";
import type { FishSchool } from "./fishes";
import { cautionLabel, p0FromSlider, p0Label, persistenceLabel, scaledBox, sliderFromP0 } from "./habits";
import { createOverlays } from "./overlays";
import type { Habits, Inspect, Life } from "./protocol";
import { bodyLength, isReplay, type PageState } from "./state";
import { codeName } from "./ticker";

/** How far a pointer may move between going down and up for a click, CSS pixels. */
export const CLICK_SLOP_PX = 5;

/** Whether a pointer that went down at `downAt` and up at (x, y) clicked (rather than dragged). */
export function isClick(downAt: [number, number] | null, x: number, y: number): downAt is [number, number] {
  return downAt !== null && Math.hypot(x - downAt[0], y - downAt[1]) <= CLICK_SLOP_PX;
}

/** What the inspector's habits note says while the habits of a newly picked fish are not shown. */
export function habitsWaitingNote(replay: boolean): string {
  return replay ? "(live runs only)" : "(waiting for the server)";
}

/** What the inspector's life rows say of a fish's life: its lineage and its age and stage. */
export function lifeText(l: Life): { lineage: string; age: string } {
  const parents = l.parents ? `child of #${l.parents[0]} and #${l.parents[1]}` : "founder";
  const age = l.age_s < 120 ? `${l.age_s.toFixed(0)} s` : `${(l.age_s / 60).toFixed(1)} min`;
  return { lineage: `#${l.serial}, generation ${l.generation}, ${parents}`, age: `${age}, ${l.stage}` };
}

export function createInspector(
  state: PageState,
  ui: Ui,
  world: { scene: Scene; camera: PerspectiveCamera; fishes: FishSchool },
  setFollow: (on: boolean) => void,
) {
  const pick = state.pick;
  const { fishes } = world;
  const overlays = createOverlays(world.scene);

  /** Picks fish `id` (null: none, closing the inspector); false if it is not in the frame on screen. */
  function pickFish(id: number | null): boolean {
    if (id === null) {
      if (pick.selected !== null) send(state, { cmd: "inspect", fish: null });
      pick.selected = null;
      pick.inspect = null;
      pick.habitsShownFor = null;
      ui.inspector.hidden = true;
      setFollow(false);
      return true;
    }
    const present = state.frame?.fishes.some((f) => f.id === id) ?? false;
    if (!present) return false;
    if (pick.selected !== id) {
      pick.inspect = null;
      pick.habitsShownFor = null;
      ui.inspLife.hidden = true;
      ui.inspSex.textContent = "…";
      ui.inspTarget.textContent = "…";
      ui.habits.disabled = true;
      ui.habitsNote.textContent = habitsWaitingNote(isReplay(state));
    }
    pick.selected = id;
    send(state, { cmd: "inspect", fish: id });
    ui.inspId.textContent = String(id);
    ui.inspector.hidden = false;
    updateInspector();
    return true;
  }

  /** A new header: the server forgets what it was asked, so the picked fish is asked for again. */
  function askAgain(): void {
    if (pick.selected !== null) send(state, { cmd: "inspect", fish: pick.selected });
  }

  /** The picked fish's readouts from the frame on screen. */
  function updateInspector(): void {
    if (pick.selected === null || !state.frame) return;
    const f = state.frame.fishes.find((x) => x.id === pick.selected);
    if (!f) {
      ui.inspIntention.textContent = "(no longer in the world)";
      return;
    }
    const header = state.header;
    const codes = header?.codes;
    ui.inspSpecies.textContent = header?.species[f.species]?.name ?? `#${f.species}`;
    ui.inspIntention.textContent = codeName(codes?.intentions, f.intention);
    ui.inspBehavior.textContent = codeName(codes?.behaviors, f.behavior);
    ui.inspMotor.textContent = codeName(codes?.motors, f.motor);
    ui.hunger.value = f.hunger;
    ui.libido.value = f.libido;
    ui.fear.value = f.fear;
    ui.hunger.title = f.hunger.toFixed(2);
    ui.libido.title = f.libido.toFixed(2);
    ui.fear.title = f.fear.toFixed(2);
  }

  /** An inspect message: shown if it is of the picked fish. */
  function showInspect(i: Inspect): void {
    if (i.fish !== pick.selected) return;
    pick.inspect = i;
    ui.inspSex.textContent = i.male === null ? "—" : i.male ? "male" : "female";
    ui.inspTarget.textContent = i.target ? `${i.target_kind ?? "point"} at ${i.target.map((c) => c.toFixed(2)).join(", ")}` : "none";
    if (i.intention) ui.inspIntention.textContent = i.intention;
    if (i.behavior) ui.inspBehavior.textContent = i.behavior;
    if (i.motor) ui.inspMotor.textContent = i.motor;
    showLife(i.life);
    if (i.habits && !isReplay(state)) {
      ui.habits.disabled = false;
      ui.habitsNote.textContent = "";
      if (pick.habitsShownFor !== i.fish) {
        pick.habitsShownFor = i.fish;
        pick.baseBox = [...i.habits.sensitivity_box];
        ui.box.value = "0";
      }
      showHabits(i.habits);
    }
  }

  /** The picked fish's lineage, age and genome (hidden in a world without life). */
  function showLife(l: Life | null): void {
    ui.inspLife.hidden = l === null;
    if (!l) return;
    const t = lifeText(l);
    ui.inspLineage.textContent = t.lineage;
    ui.inspAge.textContent = t.age;
    const rows = l.genes.map(([k, v]) => [k, Math.abs(v) >= 100 || v === Math.round(v) ? v.toFixed(0) : v.toPrecision(3)]);
    if (l.pattern) rows.push(["pattern", l.pattern]);
    if (l.color) rows.push(["colour", `rgb(${l.color.join(", ")})`]);
    ui.inspGenome.replaceChildren(
      ...rows.map(([k, v]) => {
        const tr = document.createElement("tr");
        for (const text of [k, v]) {
          const td = document.createElement("td");
          td.textContent = text;
          tr.append(td);
        }
        return tr;
      }),
    );
  }

  /** After a status: habits can be edited in live runs only. */
  function showMode(): void {
    const replay = isReplay(state);
    ui.habits.disabled = replay || !pick.inspect?.habits;
    if (replay) ui.habitsNote.textContent = "(live runs only)";
  }

  /** Shows a fish's habits in the controls, except the one being edited. */
  function showHabits(h: Habits): void {
    const active = document.activeElement;
    if (active !== ui.light) ui.light.value = h.likes_light;
    if (active !== ui.temperature) ui.temperature.value = h.likes_temperature;
    if (active !== ui.schools) ui.schools.checked = h.schools;
    if (active !== ui.p0) ui.p0.value = String(sliderFromP0(h.p0));
    ui.p0Value.textContent = p0Label(h.p0);
    if (active !== ui.persistence) ui.persistence.value = String(h.persistence);
    ui.persistenceValue.textContent = persistenceLabel(h.persistence);
    ui.boxValue.textContent = cautionLabel(Number(ui.box.value));
  }

  /** Places the picked fish's marker, target line, view volume and collision box. */
  function updateOverlays(): void {
    const pose = pick.selected === null ? null : fishes.poseOf(pick.selected);
    const bl = pose ? bodyLength(state, pose.species) : 0;
    overlays.place(pose, pick.inspect, bl, { view: ui.showView.checked, box: ui.showBox.checked });
  }

  function sendHabits(h: Partial<Habits>): void {
    if (pick.selected !== null) send(state, { cmd: "habits", fish: pick.selected, habits: h });
  }

  /** Listens to clicks on the canvas (a pick), the close button and the habit controls. */
  function bind(): void {
    const { canvas } = ui;
    const raycaster = new Raycaster();
    const pointer = new Vector2();
    canvas.addEventListener("pointerdown", (e) => (pick.downAt = [e.clientX, e.clientY]));
    canvas.addEventListener("pointerup", (e) => {
      if (!isClick(pick.downAt, e.clientX, e.clientY)) return;
      pick.downAt = null;
      const r = canvas.getBoundingClientRect();
      pointer.set(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
      raycaster.setFromCamera(pointer, world.camera);
      const id = fishes.pick(raycaster);
      if (id !== null) pickFish(id);
    });
    ui.inspClose.addEventListener("click", () => pickFish(null));
    ui.light.addEventListener("change", () => sendHabits({ likes_light: ui.light.value as Habits["likes_light"] }));
    ui.temperature.addEventListener("change", () => sendHabits({ likes_temperature: ui.temperature.value as Habits["likes_temperature"] }));
    ui.schools.addEventListener("change", () => sendHabits({ schools: ui.schools.checked }));
    ui.p0.addEventListener("input", () => (ui.p0Value.textContent = p0Label(p0FromSlider(Number(ui.p0.value)))));
    ui.p0.addEventListener("change", () => sendHabits({ p0: p0FromSlider(Number(ui.p0.value)) }));
    ui.persistence.addEventListener("input", () => (ui.persistenceValue.textContent = persistenceLabel(Number(ui.persistence.value))));
    ui.persistence.addEventListener("change", () => sendHabits({ persistence: Number(ui.persistence.value) }));
    ui.box.addEventListener("input", () => (ui.boxValue.textContent = cautionLabel(Number(ui.box.value))));
    ui.box.addEventListener("change", () => {
      if (pick.baseBox) sendHabits({ sensitivity_box: scaledBox(pick.baseBox, Number(ui.box.value)) });
    });
  }

  return { pickFish, askAgain, updateInspector, showInspect, showMode, updateOverlays, bind };
}

export type Inspector = ReturnType<typeof createInspector>;
