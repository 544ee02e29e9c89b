// The page of `shoal view`: connects to the server's WebSocket (subprotocol shoal.v1),
// draws each frame with three.js, and sends the user's commands back. The DOM ids and
// `window.shoal` are the contract browser tests rely on (docs/viewer-page.md).

import "./style.css";
import {
  ACESFilmicToneMapping,
  BufferAttribute,
  BufferGeometry,
  Color,
  ConeGeometry,
  DoubleSide,
  EdgesGeometry,
  BoxGeometry,
  Group,
  Line,
  LineBasicMaterial,
  LineSegments,
  Matrix4,
  Mesh,
  MeshBasicMaterial,
  PCFShadowMap,
  PerspectiveCamera,
  Raycaster,
  Scene,
  SphereGeometry,
  Vector2,
  Vector3,
  WebGLRenderer,
} from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { cameraAt, type CameraScript } from "./camera";
import { toThree } from "./coords";
import { basis, buildStatic, caustics, FoodParticles, Hook, Plants, setupWater, updateFog } from "./environment";
import { FishSchool } from "./fishes";
import {
  cautionLabel,
  p0FromSlider,
  p0Label,
  persistenceLabel,
  scaledBox,
  sliderFromP0,
} from "./habits";
import {
  decodeMessage,
  encodeCommand,
  PROTOCOL,
  type Command,
  type Frame,
  type Habits,
  type Header,
  type Inspect,
  type Status,
} from "./protocol";
import { ReplayIndex } from "./replay";
import { DEFAULT_SCENE, readScene, seabedHeight, type SceneInfo } from "./scene";
import { codeName, eventText } from "./ticker";

const $ = <T extends HTMLElement = HTMLElement>(id: string): T => {
  const e = document.getElementById(id);
  if (!e) throw new Error(`the page lacks #${id}`);
  return e as T;
};

const canvas = $<HTMLCanvasElement>("view");
const banner = $("banner");
const ui = {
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

// ---------------------------------------------------------------------------------------
// Banner: errors from the server, the protocol and the page itself.

let bannerTimer: number | undefined;
let bannerSticky = false;

/** Shows `text`; a sticky banner (a lost connection, a protocol mismatch) stays until cleared. */
function showBanner(text: string, sticky: boolean): void {
  if (bannerSticky && !sticky) return;
  banner.textContent = text;
  banner.hidden = false;
  bannerSticky = sticky;
  window.clearTimeout(bannerTimer);
  if (!sticky) bannerTimer = window.setTimeout(() => (banner.hidden = true), 8000);
}

function clearBanner(): void {
  bannerSticky = false;
  banner.hidden = true;
  banner.textContent = "";
}

// ---------------------------------------------------------------------------------------
// three.js

const scene = new Scene();
const camera = new PerspectiveCamera(50, 1, 0.02, 500);
let renderer: WebGLRenderer | null = null;
try {
  renderer = new WebGLRenderer({ canvas, antialias: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
  renderer.shadowMap.enabled = true;
  renderer.shadowMap.type = PCFShadowMap;
  renderer.toneMapping = ACESFilmicToneMapping;
  renderer.toneMappingExposure = 1.1;
} catch (e) {
  renderer = null;
  showBanner(`WebGL is not available, so the view cannot be drawn (${(e as Error).message}); the panels still work.`, false);
}
const controls = new OrbitControls(camera, canvas);
controls.enableDamping = true;
controls.dampingFactor = 0.12;

const fishes = new FishSchool();
const plants = new Plants();
const dynamic = new Group();
dynamic.name = "dynamic";
const food = new FoodParticles(dynamic);
const hook = new Hook();
dynamic.add(fishes.mesh, fishes.wire, plants.mesh, hook.group);
scene.add(dynamic);

// Overlays of the picked fish: its target, view volume and collision box.
const targetLine = new Line(
  new BufferGeometry().setAttribute("position", new BufferAttribute(new Float32Array(6), 3)),
  new LineBasicMaterial({ color: 0xffe060, depthTest: false, transparent: true }),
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

let staticGroup: Group | null = null;
let sceneInfo: SceneInfo = DEFAULT_SCENE;

function resize(): void {
  const w = canvas.clientWidth || window.innerWidth;
  const h = canvas.clientHeight || window.innerHeight;
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
  renderer?.setSize(w, h, false);
}
window.addEventListener("resize", resize);
resize();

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

// ---------------------------------------------------------------------------------------
// State

let header: Header | null = null;
let frame: Frame | null = null;
let pendingFrame: Frame | null = null;
let pendingMs = 0;
let status: Status | null = null;
let selected: number | null = null;
let inspect: Inspect | null = null;
let habitsShownFor: number | null = null;
let baseBox: [number, number, number] | null = null;
let following = false;
/** Whether the scene's scripted camera drives the view (and its script, when it has one). */
let scripted = false;
let cameraScript: CameraScript | null = null;
let lastSceneText: string | null = null;
let wireframe = false;
let paused = false;
const replayIndex = new ReplayIndex();
let scrubbing = false;

const stats = { frameCount: 0, renderedFrames: 0, lastFrameMs: 0, totalMs: 0 };

// ---------------------------------------------------------------------------------------
// Connection

let ws: WebSocket | null = null;
let retryMs = 500;
let fatal = false;

/** The subprotocol offered: `?protocol=` replaces it, to see how a mismatch is reported. */
function offeredProtocol(): string {
  return new URLSearchParams(location.search).get("protocol") || PROTOCOL;
}

function wsUrl(): string {
  const q = new URLSearchParams(location.search).get("ws");
  if (q) return q;
  return `${location.protocol === "https:" ? "wss" : "ws"}://${location.host}/ws`;
}

function send(c: Command): void {
  if (ws && ws.readyState === WebSocket.OPEN) ws.send(encodeCommand(c));
}

function connect(): void {
  let sock: WebSocket;
  try {
    sock = new WebSocket(wsUrl(), [offeredProtocol()]);
  } catch (e) {
    showBanner(`cannot connect to the server: ${(e as Error).message}`, true);
    return;
  }
  sock.binaryType = "arraybuffer";
  ws = sock;
  sock.onopen = () => {
    retryMs = 500;
    if (sock.protocol && sock.protocol !== offeredProtocol()) {
      showBanner(`protocol mismatch: the server answered ${sock.protocol}, this page speaks ${offeredProtocol()}`, true);
    }
  };
  sock.onmessage = (e: MessageEvent) => onMessage(e.data as ArrayBuffer | string);
  sock.onclose = () => {
    if (ws !== sock) return;
    ws = null;
    if (fatal) return;
    showBanner("disconnected from the server; reconnecting…", true);
    window.setTimeout(connect, retryMs);
    retryMs = Math.min(retryMs * 2, 5000);
  };
}

function onMessage(data: ArrayBuffer | string): void {
  try {
    handle(data);
  } catch (e) {
    // A ProtocolError names what was malformed; anything else is this page's fault.
    showBanner(`${(e as Error).message}`, false);
  }
}

function handle(data: ArrayBuffer | string): void {
  const t0 = performance.now();
  const m = decodeMessage(data);
  switch (m.type) {
    case "error":
      // A protocol mismatch closes the connection: say so and do not retry.
      if (/protocol mismatch/i.test(m.message)) fatal = true;
      showBanner(m.message, fatal);
      break;
    case "header":
      onHeader(m.header);
      break;
    case "frame":
      stats.frameCount++;
      if (status?.mode === "replay") replayIndex.frame(m.frame.time);
      onEvents(m.frame);
      pendingFrame = m.frame;
      pendingMs += performance.now() - t0;
      break;
    case "status":
      onStatus(m.status);
      break;
    case "inspect":
      onInspect(m.inspect);
      break;
    case "unknown":
      break;
  }
}

function onHeader(h: Header): void {
  if (bannerSticky && !fatal) clearBanner();
  header = h;
  fishes.resetColors();
  sceneInfo = readScene(h.scene, h.scene_format);
  if (sceneInfo.error) showBanner(`${sceneInfo.error}; the seabed and rocks are not drawn`, false);
  ui.title.textContent = sceneInfo.name ? `Shoal · ${sceneInfo.name}` : "Shoal";
  ui.title.title = `${h.software || "shoal"}, seed ${h.seed}, dt ${h.dt.toPrecision(4)} s`;
  // Rebuild the static world.
  if (staticGroup) {
    scene.remove(staticGroup);
    staticGroup.traverse((o) => {
      if (o instanceof Mesh || o instanceof LineSegments) {
        o.geometry.dispose();
        for (const m of Array.isArray(o.material) ? o.material : [o.material]) m.dispose();
      }
    });
  }
  for (const c of [...scene.children]) if (c.type.endsWith("Light")) scene.remove(c);
  setupWater(scene, sceneInfo);
  staticGroup = buildStatic(sceneInfo, (x, y) => seabedHeight(sceneInfo, x, y));
  scene.add(staticGroup);
  placeCamera(sceneInfo);
  // The scene camera: offered when the scene has a script, and on when a scene is first
  // shown (the paper's animations were scripted); the same scene sent again after a
  // reconnection keeps the user's choice.
  cameraScript = sceneInfo.cameraScript;
  ui.sceneCamera.hidden = cameraScript === null;
  const newScene = h.scene !== lastSceneText;
  lastSceneText = h.scene;
  setScripted(cameraScript !== null && (newScene || scripted));
  if (selected !== null) send({ cmd: "inspect", fish: selected });
}

function onStatus(s: Status): void {
  status = s;
  paused = s.paused;
  ui.pause.textContent = paused ? "Play" : "Pause";
  ui.steps.textContent = String(Math.round(s.steps_per_s));
  if (s.fish !== null && !frame) ui.fish.textContent = String(s.fish);
  const speed = String(s.speed);
  if (document.activeElement !== ui.speed && [...ui.speed.options].some((o) => o.value === speed)) ui.speed.value = speed;
  const isReplay = s.mode === "replay";
  ui.replay.hidden = !isReplay;
  ui.step.title = isReplay ? "Next frame (.)" : "One step (.)";
  if (isReplay) {
    ui.scrubber.max = String(Math.max(0, s.frames - 1));
    ui.frameTotal.textContent = String(s.frames);
    replayIndex.status(s.frame, s.time, s.frames);
    if (!scrubbing) showReplayFrame();
  }
  ui.habits.disabled = isReplay || !inspect?.habits;
  if (isReplay) ui.habitsNote.textContent = "(live runs only)";
}

function showReplayFrame(): void {
  if (scrubbing) return;
  ui.frameLabel.textContent = String(replayIndex.current);
  ui.scrubber.value = String(replayIndex.current);
}

function onEvents(f: Frame): void {
  const lines: [string, string][] = [];
  for (const e of f.events) {
    const t = eventText(e);
    if (t) lines.push([e.type, t]);
  }
  if (lines.length === 0) return;
  for (const [type, text] of lines.slice(-8)) {
    const li = document.createElement("li");
    li.dataset.type = type;
    li.textContent = `${f.time.toFixed(1)} s  ${text}`;
    ui.events.prepend(li);
  }
  while (ui.events.children.length > 8) ui.events.lastElementChild?.remove();
}

function onInspect(i: Inspect): void {
  if (i.fish !== selected) return;
  inspect = i;
  ui.inspSex.textContent = i.male === null ? "—" : i.male ? "male" : "female";
  ui.inspTarget.textContent = i.target ? `${i.target_kind ?? "point"} at ${i.target.map((c) => c.toFixed(2)).join(", ")}` : "none";
  if (i.intention) ui.inspIntention.textContent = i.intention;
  if (i.behavior) ui.inspBehavior.textContent = i.behavior;
  if (i.motor) ui.inspMotor.textContent = i.motor;
  const replay = status?.mode === "replay";
  if (i.habits && !replay) {
    ui.habits.disabled = false;
    ui.habitsNote.textContent = "";
    if (habitsShownFor !== i.fish) {
      habitsShownFor = i.fish;
      baseBox = [...i.habits.sensitivity_box];
      ui.box.value = "0";
    }
    showHabits(i.habits);
  }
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

// ---------------------------------------------------------------------------------------
// Picking and the inspector

function pickFish(id: number | null): boolean {
  if (id === null) {
    if (selected !== null) send({ cmd: "inspect", fish: null });
    selected = null;
    inspect = null;
    habitsShownFor = null;
    ui.inspector.hidden = true;
    setFollow(false);
    return true;
  }
  const present = frame?.fishes.some((f) => f.id === id) ?? false;
  if (!present) return false;
  if (selected !== id) {
    inspect = null;
    habitsShownFor = null;
    ui.inspSex.textContent = "…";
    ui.inspTarget.textContent = "…";
    ui.habits.disabled = true;
    ui.habitsNote.textContent = status?.mode === "replay" ? "(live runs only)" : "(waiting for the server)";
  }
  selected = id;
  send({ cmd: "inspect", fish: id });
  ui.inspId.textContent = String(id);
  ui.inspector.hidden = false;
  updateInspector();
  return true;
}

function updateInspector(): void {
  if (selected === null || !frame) return;
  const f = frame.fishes.find((x) => x.id === selected);
  if (!f) {
    ui.inspIntention.textContent = "(no longer in the world)";
    return;
  }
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

const raycaster = new Raycaster();
const pointer = new Vector2();
let downAt: [number, number] | null = null;
canvas.addEventListener("pointerdown", (e) => (downAt = [e.clientX, e.clientY]));
canvas.addEventListener("pointerup", (e) => {
  if (!downAt || Math.hypot(e.clientX - downAt[0], e.clientY - downAt[1]) > 5) return;
  downAt = null;
  const r = canvas.getBoundingClientRect();
  pointer.set(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(pointer, camera);
  const id = fishes.pick(raycaster);
  if (id !== null) pickFish(id);
});

function bodyLength(species: number): number {
  return inspect?.body_length ?? header?.species[species]?.body_length ?? 0.3;
}

/** Places the picked fish's marker, target line, view volume and collision box. */
function updateOverlays(): void {
  const pose = selected === null ? null : fishes.poseOf(selected);
  marker.visible = pose !== null;
  if (!pose) {
    targetLine.visible = viewVolume.visible = collisionBox.visible = false;
    return;
  }
  const bl = bodyLength(pose.species);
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
    (targetLine.material as LineBasicMaterial).color.setHex(inspect?.target_kind === "fish" ? 0xff6050 : 0xffe060);
  }
  const view = inspect?.view;
  viewVolume.visible = ui.showView.checked && !!view;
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
  collisionBox.visible = ui.showBox.checked && !!box;
  if (box) {
    // Half extents forward, sideways, vertical in body lengths, about the body's centre.
    const m = new Matrix4().compose(pose.centre, basis(pose.forward, pose.up), new Vector3(box[0] * bl, box[2] * bl, box[1] * bl));
    collisionBox.matrixAutoUpdate = false;
    collisionBox.matrix.copy(m);
    collisionBox.matrixWorldNeedsUpdate = true;
  }
}

// ---------------------------------------------------------------------------------------
// Camera following

function setFollow(on: boolean): void {
  if (on) setScripted(false);
  if (on && selected === null && frame && frame.fishes.length > 0) pickFish(frame.fishes[0].id);
  following = on && selected !== null;
  ui.follow.setAttribute("aria-pressed", String(following));
  if (following) {
    const pose = fishes.poseOf(selected as number);
    if (pose) {
      const bl = bodyLength(pose.species);
      controls.target.copy(pose.centre);
      // Beside, behind and above the fish, to see it swim.
      const side = new Vector3().crossVectors(pose.forward, new Vector3(0, 1, 0)).normalize();
      camera.position.copy(pose.centre).addScaledVector(pose.forward, -2.5 * bl).addScaledVector(side, 3 * bl).add(new Vector3(0, 1.2 * bl, 0));
      controls.update();
    }
  }
}

let lastFollow = performance.now();

/**
 * Moves the orbit's target and the eye together towards the followed fish, so the user's
 * orbit about it is kept; eased (a quarter-second time constant) so that the body's own
 * wag does not shake the view.
 */
function followFish(): void {
  const now = performance.now();
  const dt = Math.min(0.25, (now - lastFollow) / 1000);
  lastFollow = now;
  if (!following || selected === null) return;
  const pose = fishes.poseOf(selected);
  if (!pose) return;
  const d = pose.centre.clone().sub(controls.target).multiplyScalar(1 - Math.exp(-dt / 0.25));
  controls.target.add(d);
  camera.position.add(d);
}

// ---------------------------------------------------------------------------------------
// The scene's scripted camera

/** Turns the scripted camera on (which turns following off) or off; off without a script. */
function setScripted(on: boolean): void {
  scripted = on && cameraScript !== null;
  ui.sceneCamera.setAttribute("aria-pressed", String(scripted));
  if (scripted && following) setFollow(false);
  if (scripted) driveCamera();
}

const lookAt = new Vector3();

/**
 * Puts the camera where the script has it at the simulated time of the frame on screen
 * (0 before the first frame). The orbit's target goes to the looked-at point, so that the
 * fog is measured from it and an orbit started from here turns about it.
 */
function driveCamera(): void {
  if (!scripted || !cameraScript) return;
  const v = cameraAt(cameraScript, frame?.time ?? 0);
  toThree(...v.position, camera.position);
  toThree(...v.lookAt, lookAt);
  controls.target.copy(lookAt);
  camera.lookAt(lookAt);
  if (camera.fov !== v.fov) {
    camera.fov = v.fov;
    camera.updateProjectionMatrix();
  }
}

// A user's orbit, zoom or pan (a camera change between the orbit's start and end events,
// so that a click to pick a fish does not count) hands the view back to the user.
let orbiting = false;
controls.addEventListener("start", () => (orbiting = true));
controls.addEventListener("end", () => (orbiting = false));
controls.addEventListener("change", () => {
  if (orbiting && scripted) setScripted(false);
});

// ---------------------------------------------------------------------------------------
// Capture

let recorder: MediaRecorder | null = null;
let chunks: Blob[] = [];

function toggleCapture(): void {
  if (recorder) {
    recorder.stop();
    return;
  }
  if (typeof MediaRecorder === "undefined" || !canvas.captureStream) {
    showBanner("this browser cannot record the canvas (no MediaRecorder)", false);
    return;
  }
  const type = ["video/webm;codecs=vp9", "video/webm;codecs=vp8", "video/webm"].find((t) => MediaRecorder.isTypeSupported(t));
  if (!type) {
    showBanner("this browser cannot record WebM video", false);
    return;
  }
  const r = new MediaRecorder(canvas.captureStream(30), { mimeType: type, videoBitsPerSecond: 8_000_000 });
  chunks = [];
  r.ondataavailable = (e) => {
    if (e.data.size > 0) chunks.push(e.data);
  };
  r.onstop = () => {
    const blob = new Blob(chunks, { type: "video/webm" });
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = `shoal-${sceneInfo.name || "view"}-${new Date().toISOString().replace(/[:.]/g, "-")}.webm`;
    document.body.append(a);
    a.click();
    a.remove();
    window.setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
    recorder = null;
    ui.capture.textContent = "Record";
    ui.capture.setAttribute("aria-pressed", "false");
  };
  r.start(1000);
  recorder = r;
  ui.capture.textContent = "Stop";
  ui.capture.setAttribute("aria-pressed", "true");
}

// ---------------------------------------------------------------------------------------
// Controls

function togglePause(): void {
  paused = !paused;
  send({ cmd: paused ? "pause" : "play" });
  ui.pause.textContent = paused ? "Play" : "Pause";
}

function toggleWireframe(): void {
  wireframe = !wireframe;
  fishes.setWireframe(wireframe);
  ui.wireframe.setAttribute("aria-pressed", String(wireframe));
  if (frame) fishes.update(frame, header);
}

ui.pause.addEventListener("click", togglePause);
ui.step.addEventListener("click", () => {
  if (!paused) togglePause();
  send({ cmd: "step" });
});
ui.speed.addEventListener("change", () => send({ cmd: "speed", value: Number(ui.speed.value) }));
ui.wireframe.addEventListener("click", toggleWireframe);
ui.follow.addEventListener("click", () => setFollow(!following));
ui.sceneCamera.addEventListener("click", () => setScripted(!scripted));
ui.capture.addEventListener("click", toggleCapture);
ui.inspClose.addEventListener("click", () => pickFish(null));

let seekTimer: number | undefined;
ui.scrubber.addEventListener("input", () => {
  scrubbing = true;
  ui.frameLabel.textContent = ui.scrubber.value;
  // At most one seek every 50 ms while dragging.
  if (seekTimer === undefined) {
    seekTimer = window.setTimeout(() => {
      seekTimer = undefined;
      replayIndex.seek(Number(ui.scrubber.value));
      send({ cmd: "seek", frame: Number(ui.scrubber.value) });
    }, 50);
  }
});
ui.scrubber.addEventListener("change", () => {
  window.clearTimeout(seekTimer);
  seekTimer = undefined;
  const target = Number(ui.scrubber.value);
  replayIndex.seek(target);
  send({ cmd: "seek", frame: target });
  scrubbing = false;
  showReplayFrame();
});

function sendHabits(h: Partial<Habits>): void {
  if (selected !== null) send({ cmd: "habits", fish: selected, habits: h });
}
ui.light.addEventListener("change", () => sendHabits({ likes_light: ui.light.value as Habits["likes_light"] }));
ui.temperature.addEventListener("change", () => sendHabits({ likes_temperature: ui.temperature.value as Habits["likes_temperature"] }));
ui.schools.addEventListener("change", () => sendHabits({ schools: ui.schools.checked }));
ui.p0.addEventListener("input", () => (ui.p0Value.textContent = p0Label(p0FromSlider(Number(ui.p0.value)))));
ui.p0.addEventListener("change", () => sendHabits({ p0: p0FromSlider(Number(ui.p0.value)) }));
ui.persistence.addEventListener("input", () => (ui.persistenceValue.textContent = persistenceLabel(Number(ui.persistence.value))));
ui.persistence.addEventListener("change", () => sendHabits({ persistence: Number(ui.persistence.value) }));
ui.box.addEventListener("input", () => (ui.boxValue.textContent = cautionLabel(Number(ui.box.value))));
ui.box.addEventListener("change", () => {
  if (baseBox) sendHabits({ sensitivity_box: scaledBox(baseBox, Number(ui.box.value)) });
});

window.addEventListener("keydown", (e) => {
  if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
  if (e.key === " ") {
    e.preventDefault();
    togglePause();
  } else if (e.key === ".") ui.step.click();
  else if (e.key === "w") toggleWireframe();
  else if (e.key === "f") setFollow(!following);
  else if (e.key === "c") setScripted(!scripted);
  else if (e.key === "Escape") pickFish(null);
});

// ---------------------------------------------------------------------------------------
// The loop

function applyFrame(f: Frame): void {
  frame = f;
  fishes.update(f, header);
  plants.update(f);
  food.update(f);
  hook.update(f);
  ui.fish.textContent = String(f.fishes.length);
  ui.time.textContent = f.time.toFixed(1);
  if (status?.mode === "replay") showReplayFrame();
  updateInspector();
}

function loop(): void {
  requestAnimationFrame(loop);
  const t0 = performance.now();
  const f = pendingFrame;
  if (f) {
    pendingFrame = null;
    try {
      applyFrame(f);
    } catch (e) {
      showBanner(`could not draw the frame: ${(e as Error).message}`, false);
    }
  }
  caustics.time.value = performance.now() / 1000;
  try {
    followFish();
    updateOverlays();
    // While the script drives the camera the orbit is left alone: its update would apply
    // what is left of a damped drag on top of the script's view.
    if (scripted) driveCamera();
    else controls.update();
    updateFog(scene, camera.position.distanceTo(controls.target), sceneInfo.visibility);
    renderer?.render(scene, camera);
  } catch (e) {
    showBanner(`rendering failed: ${(e as Error).message}`, false);
  }
  if (f) {
    const ms = pendingMs + performance.now() - t0;
    pendingMs = 0;
    stats.lastFrameMs = ms;
    stats.totalMs += ms;
    stats.renderedFrames++;
  }
}

// ---------------------------------------------------------------------------------------
// Test hooks

function fishScreenPosition(id: number): { x: number; y: number } | null {
  const pose = fishes.poseOf(id);
  if (!pose) return null;
  camera.updateMatrixWorld();
  const v = pose.centre.clone().project(camera);
  if (v.z < -1 || v.z > 1 || Math.abs(v.x) > 1 || Math.abs(v.y) > 1) return null;
  const r = canvas.getBoundingClientRect();
  return { x: r.left + ((v.x + 1) / 2) * r.width, y: r.top + ((1 - v.y) / 2) * r.height };
}

const api = {
  pickFish: (id: number) => pickFish(id),
  fishScreenPosition,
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
    return stats.renderedFrames ? stats.totalMs / stats.renderedFrames : 0;
  },
  get selected() {
    return selected;
  },
  get webgl() {
    return renderer !== null;
  },
  /** Whether the scene's scripted camera drives the view. */
  get cameraScripted() {
    return scripted;
  },
};
declare global {
  interface Window {
    shoal: typeof api;
  }
}
window.shoal = api;

// A fresh water scene until the header comes.
scene.background = new Color(0x0f4f66);
connect();
loop();
