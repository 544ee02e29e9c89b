// The page's elements, looked up once by their ids: the DOM ids are the contract browser
// tests rely on (docs/viewer-page.md), so they are kept as they are.

const $ = <T extends HTMLElement = HTMLElement>(id: string): T => {
  const e = document.getElementById(id);
  if (!e) throw new Error(`the page lacks #${id}`);
  return e as T;
};

/** Every element the page's script uses; throws naming the first one the page lacks. */
export function findUi() {
  return {
    canvas: $<HTMLCanvasElement>("view"),
    banner: $("banner"),
    title: $("hud-title"),
    fish: $("hud-fish"),
    steps: $("hud-steps"),
    time: $("hud-time"),
    events: $<HTMLUListElement>("events"),
    pause: $<HTMLButtonElement>("btn-pause"),
    step: $<HTMLButtonElement>("btn-step"),
    speed: $<HTMLSelectElement>("speed"),
    wireframe: $<HTMLButtonElement>("btn-wireframe"),
    follow: $<HTMLButtonElement>("btn-follow"),
    sceneCamera: $<HTMLButtonElement>("btn-camera"),
    capture: $<HTMLButtonElement>("btn-capture"),
    replay: $("replay"),
    scrubber: $<HTMLInputElement>("scrubber"),
    frameLabel: $("frame-label"),
    frameTotal: $("frame-total"),
    inspector: $("inspector"),
    inspClose: $<HTMLButtonElement>("inspector-close"),
    inspId: $("inspector-id"),
    inspSpecies: $("inspector-species"),
    inspSex: $("inspector-sex"),
    inspIntention: $("inspector-intention"),
    inspBehavior: $("inspector-behavior"),
    inspMotor: $("inspector-motor"),
    inspTarget: $("inspector-target"),
    hunger: $<HTMLMeterElement>("inspector-hunger"),
    libido: $<HTMLMeterElement>("inspector-libido"),
    fear: $<HTMLMeterElement>("inspector-fear"),
    inspLife: $("inspector-life"),
    hudLife: $("hud-life"),
    inspLineage: $("inspector-lineage"),
    inspAge: $("inspector-age"),
    inspGenome: $<HTMLTableElement>("inspector-genome"),
    showView: $<HTMLInputElement>("show-view"),
    showBox: $<HTMLInputElement>("show-box"),
    habits: $<HTMLFieldSetElement>("habits"),
    habitsNote: $("habits-note"),
    light: $<HTMLSelectElement>("habit-light"),
    temperature: $<HTMLSelectElement>("habit-temperature"),
    schools: $<HTMLInputElement>("habit-schools"),
    p0: $<HTMLInputElement>("habit-p0"),
    p0Value: $("habit-p0-value"),
    persistence: $<HTMLInputElement>("habit-persistence"),
    persistenceValue: $("habit-persistence-value"),
    box: $<HTMLInputElement>("habit-box"),
    boxValue: $("habit-box-value"),
  };
}

export type Ui = ReturnType<typeof findUi>;

/** What the page's keyboard shortcuts do. */
export type Shortcut = "pause" | "step" | "wireframe" | "follow" | "sceneCamera" | "close";

const SHORTCUTS: Record<string, Shortcut> = {
  " ": "pause",
  ".": "step",
  w: "wireframe",
  f: "follow",
  c: "sceneCamera",
  Escape: "close",
};

/** The shortcut of a key (KeyboardEvent.key), or null: space, `.`, w, f, c and Esc. */
export function shortcutFor(key: string): Shortcut | null {
  return Object.hasOwn(SHORTCUTS, key) ? SHORTCUTS[key] : null;
}
