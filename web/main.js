// The viewer's controls: pose a query, send it to /v1/plan and /v1/ik, draw and play the answers.
import * as api from "./api.js";
import { armShape, robotSections } from "./kinematics.js";
import { Motion } from "./motion.js";
import { FIELDS, describe, newObstacle, toApi } from "./obstacles.js";
import { COLORS, Scene3D } from "./scene.js";

const $ = (id) => document.getElementById(id);
const TRAJECTORY_DT = 0.02;  // seconds between trajectory samples asked of the server
const MAX_PATH_POINTS = 600;  // tip path samples drawn per motion

const state = {
  robots: null, robotName: null,  // GET /v1/robots' list (null: an older server) and the robot shown
  info: null, robot: null, cubeSize: 0.01,
  sections: null,  // the robot's geometry per section, base to tip (robotSections: the legacy form is 3 copies)
  start: { kind: "id", id: 0 }, startLengths: null,
  goal: [0.1, 0.2, 0.3],
  direction: null,  // {direction: [x, y, z] (unit), tolerance_deg} or null: a point goal
  obstacles: [], selected: -1,
  answers: { plan: null, ik: null }, motions: { plan: null, ik: null },
  which: "plan", t: 0, playing: false, shown: null,
  refusedOnPurpose: 0,
};
const scene = new Scene3D($("view"));
window.viewer = { state, scene, toApi, api };  // read by the browser test

function setBusy(kind, text) {
  document.body.dataset.state = kind;
  $("message").textContent = text || "";
  $("message").className = kind === "error" ? "error" : "muted";
}

function armRadius() {
  const r = Number($("arm-radius").value);
  return Number.isFinite(r) && r >= 0 ? r : 0;
}

function showPose(lengths) {
  state.shown = lengths;
  scene.setArm(lengths, armRadius());
}

// ---- start ----
async function setStartId(id) {
  const answer = await api.fk({ id });
  state.start = { kind: "id", id };
  state.startLengths = answer.lengths;
  $("start-id").value = id;
  $("start-mode").textContent = `tip (${answer.tip.map((x) => x.toFixed(3)).join(", ")})`;
  scene.setStartTip(answer.tip);
  clearAnswers();
  showPose(answer.lengths);
}

function useCurrentPose() {
  if (!state.shown) return;
  const lengths = state.shown.map((s) => s.slice(0, 2));
  state.start = { kind: "lengths", lengths };
  state.startLengths = state.shown;
  $("start-mode").textContent = "current pose (lengths)";
  scene.setStartTip(armShape(state.shown, state.sections).tip);
  clearAnswers();
  showPose(state.shown);
}

// ---- goal ----
function setGoal(point) {
  state.goal = point.map((x) => Math.round(x * 1e4) / 1e4);
  ["goal-x", "goal-y", "goal-z"].forEach((id, i) => ($(id).value = state.goal[i]));
  scene.setGoal(state.goal, state.cubeSize);
  scene.setGoalDirection(state.goal, state.direction);
  if (scene.pickingGoal) scene.setPickingGoal(true, state.goal[2]);
}

function goalFromInputs() {
  const p = ["goal-x", "goal-y", "goal-z"].map((id) => Number($(id).value));
  if (p.every(Number.isFinite)) setGoal(p);
}

// The goal direction from its fields: null unless asked and valid (a zero vector asks nothing).
function directionFromInputs() {
  const d = ["goal-dx", "goal-dy", "goal-dz"].map((id) => Number($(id).value));
  const n = Math.hypot(...d), tol = Number($("goal-tolerance").value);
  state.direction = $("goal-directed").checked && n > 0 && Number.isFinite(n) && tol > 0 && tol <= 180
    ? { direction: d.map((x) => x / n), tolerance_deg: tol } : null;
  scene.setGoalDirection(state.goal, state.direction);
}

function togglePicking() {
  const on = !scene.pickingGoal;
  scene.setPickingGoal(on, state.goal[2]);
  $("goal-pick").classList.toggle("active", on);
}

// ---- obstacles ----
// state.obstacles are the panel's obstacles (obstacles.js); the scene and the server get their API form.
function redrawObstacles() {
  scene.setObstacles(state.obstacles.map(toApi), state.selected);
  // Rows are updated in place: a click on one must survive the redraw that the blur of a size field causes.
  const list = $("obstacle-list");
  const rows = [...list.querySelectorAll(".obstacle")];
  if (rows.length !== state.obstacles.length) {
    list.replaceChildren(...state.obstacles.map((_, i) => {
      const row = document.createElement("div");
      row.className = "obstacle";
      row.dataset.index = i;
      return row;
    }));
    if (!state.obstacles.length) list.textContent = "none; add one, then drag it or click it to edit";
  }
  list.querySelectorAll(".obstacle").forEach((row, i) => {
    row.classList.toggle("selected", i === state.selected);
    row.textContent = `${i === state.selected ? "▸ " : ""}${describe(state.obstacles[i])}`;
  });
}

function addObstacle(type) {
  const startTip = state.startLengths ? armShape(state.startLengths, state.sections).tip : [0, 0, 0.3];
  const center = startTip.map((x, k) => Math.round(((x + state.goal[k]) / 2) * 1e3) / 1e3);
  state.obstacles.push(newObstacle(type, center));
  selectObstacle(state.obstacles.length - 1);
}

function selectObstacle(i) {
  state.selected = i;
  showSizeFields();
  redrawObstacles();
}

function deleteObstacle() {
  if (state.selected < 0) return;
  state.obstacles.splice(state.selected, 1);
  selectObstacle(state.obstacles.length - 1);
}

// The size fields of the selected obstacle's kind, filled with its values.
function showSizeFields() {
  const o = state.obstacles[state.selected];
  for (const f of FIELDS) {
    const shown = !!o && f.kinds.includes(o.type);
    const label = $(`ob-${f.key}`).parentElement;
    label.hidden = !shown;
    if (!shown) continue;
    label.firstChild.textContent = f.label(o) + " ";
    $(`ob-${f.key}`).value = f.get(o);
  }
}

function editSize(f) {
  const o = state.obstacles[state.selected];
  if (!o || !f.kinds.includes(o.type)) return;
  const raw = $(`ob-${f.key}`).value, v = f.options ? raw : Number(raw);
  if (f.options ? f.options.includes(v) : raw.trim() !== "" && Number.isFinite(v)) f.set(o, v);
  showSizeFields();
  redrawObstacles();
}

function moveObstacle(i, center) {
  state.obstacles[i].center = center.map((x) => Math.round(x * 1e4) / 1e4);
  redrawObstacles();
}

// ---- query ----
function buildRequest() {
  const start = state.start.kind === "id" ? { id: state.start.id } : { lengths: state.start.lengths };
  const v = Number($("vmax").value), a = Number($("amax").value);
  return {
    start, goal: state.direction ? { point: state.goal, ...state.direction } : { point: state.goal }, obstacles: state.obstacles.map(toApi),
    options: { metric: $("metric").value, refine: $("refine").value, arm_radius: armRadius(),
               trajectory: { max_velocity: v, max_acceleration: a, dt: TRAJECTORY_DT } },
  };
}

async function plan() {
  const request = buildRequest();
  setBusy("planning", "planning...");
  $("plan").disabled = true;
  try {
    const ikRequest = structuredClone(request);
    delete ikRequest.options.refine;  // a planner option; IK answers are its own iterates
    const [roadmap, ik] = await Promise.all([api.query("plan", request), api.query("ik", ikRequest)]);
    state.refusedOnPurpose += roadmap.refused + ik.refused;  // 400s the page asked for and handled
    state.answers = { plan: roadmap.answer, ik: ik.answer };
    state.motions = { plan: Motion.fromAnswer(roadmap.answer), ik: Motion.fromAnswer(ik.answer) };
    showAnswers();
    const dropped = [...new Set([...roadmap.dropped, ...ik.dropped])];
    setBusy("done", dropped.length ? `this server has no option ${dropped.join(", ")}; shown without` : "");
  } catch (e) {
    setBusy("error", e.message);
  } finally {
    $("plan").disabled = false;
  }
}

function clearAnswers() {
  state.answers = { plan: null, ik: null };
  state.motions = { plan: null, ik: null };
  scene.setCubes([], state.cubeSize);
  scene.setPaths([]);
  for (const k of ["plan", "ik"]) for (const row of ["status", "cost", "time", "waypoints", "duration", "clearance", "direction"])
    $(`${k}-${row}`).textContent = "-";
  setPlayer();
}

function tipPath(motion, color) {
  if (!motion) return null;
  const n = Math.min(MAX_PATH_POINTS, Math.max(2, Math.ceil(motion.duration / 0.02)));
  const points = [];
  for (let k = 0; k <= n; k++) points.push(armShape(motion.at((motion.duration * k) / n), state.sections).tip);
  return { points, color };
}

function showAnswers() {
  for (const k of ["plan", "ik"]) fillColumn(k, state.answers[k]);
  scene.setCubes(state.answers.plan.cube_path || [], state.cubeSize);
  scene.setPaths([tipPath(state.motions.ik, COLORS.ikPath), tipPath(state.motions.plan, COLORS.roadmapPath)]
    .filter(Boolean));
  state.t = 0;
  setPlayer();
  state.playing = currentMotion() !== null;
}

const fmt = (x, digits = 3) => (typeof x === "number" ? x.toFixed(digits) : "-");

function fillColumn(k, a) {
  const s = a.stats || {};
  $(`${k}-status`).textContent = a.status + (a.reason ? ` (${a.reason})` : "");
  $(`${k}-cost`).textContent = fmt(a.cost) + (typeof s.roadmap_cost === "number" ? ` (roadmap ${fmt(s.roadmap_cost)})` : "");
  $(`${k}-time`).textContent = typeof s.time_ms === "number" ? `${s.time_ms.toFixed(1)} ms` : "-";
  $(`${k}-waypoints`).textContent = a.waypoints ? a.waypoints.length : "-";
  const t = a.trajectory;
  $(`${k}-duration`).textContent = t ? `${fmt(t.duration, 2)} s` + (typeof t.lower_bound_s === "number" ?
    ` (≥ ${fmt(t.lower_bound_s, 2)})` : "") : a.waypoints ? "uniform" : "-";
  const clearance = typeof s.min_clearance === "number" ? s.min_clearance : t && t.min_clearance;
  $(`${k}-clearance`).textContent = typeof clearance === "number" ? `${(clearance * 1000).toFixed(1)} mm` : "-";
  $(`${k}-direction`).textContent = typeof a.direction_error_deg === "number" ? `${a.direction_error_deg.toFixed(1)}°` : "-";
}

// ---- playback ----
function currentMotion() {
  return state.motions[state.which] || null;
}

function setPlayer() {
  const m = currentMotion();
  $("play").disabled = !m;
  $("time").disabled = !m;
  $("time").max = m ? m.duration : 1;
  state.playing = false;
  showTime();
}

function showTime() {
  const m = currentMotion();
  $("time").value = state.t;
  $("time-label").textContent = `${state.t.toFixed(2)} / ${(m ? m.duration : 0).toFixed(2)} s`;
  $("play").textContent = state.playing ? "pause" : "play";
  if (m) showPose(m.at(state.t));
}

let last = performance.now();
function tick(now) {
  const m = currentMotion();
  if (state.playing && m) {
    state.t = Math.min(m.duration, state.t + (now - last) / 1000);
    if (state.t >= m.duration) state.playing = false;
    showTime();
  }
  last = now;
  requestAnimationFrame(tick);
}

function togglePlay() {
  const m = currentMotion();
  if (!m) return;
  if (!state.playing && state.t >= m.duration) state.t = 0;
  state.playing = !state.playing;
  showTime();
}

// ---- wiring ----
function wire() {
  $("start-id").addEventListener("change", () => setStartId(Number($("start-id").value)).catch((e) => setBusy("error", e.message)));
  $("start-random").addEventListener("click", () =>
    setStartId(Math.floor(Math.random() * state.info.configurations)).catch((e) => setBusy("error", e.message)));
  $("start-current").addEventListener("click", useCurrentPose);
  for (const id of ["goal-x", "goal-y", "goal-z"]) $(id).addEventListener("change", goalFromInputs);
  for (const id of ["goal-directed", "goal-dx", "goal-dy", "goal-dz", "goal-tolerance"])
    $(id).addEventListener("change", directionFromInputs);
  $("goal-pick").addEventListener("click", togglePicking);
  for (const type of ["sphere", "box", "capsule", "points"]) $(`add-${type}`).addEventListener("click", () => addObstacle(type));
  $("obstacle-delete").addEventListener("click", deleteObstacle);
  $("obstacle-list").addEventListener("click", (ev) => {
    const row = ev.target.closest(".obstacle");
    if (row) selectObstacle(Number(row.dataset.index));
  });
  for (const f of FIELDS) $(`ob-${f.key}`).addEventListener("change", () => editSize(f));
  $("arm-radius").addEventListener("change", () => state.shown && showPose(state.shown));
  $("plan").addEventListener("click", plan);
  $("play").addEventListener("click", togglePlay);
  document.addEventListener("keydown", (ev) => {
    if (ev.code === "Space" && !["INPUT", "SELECT", "BUTTON"].includes(document.activeElement.tagName)) {
      ev.preventDefault();
      togglePlay();
    }
  });
  $("time").addEventListener("input", () => {
    state.t = Number($("time").value);
    state.playing = false;
    showTime();
  });
  for (const r of document.querySelectorAll("input[name=play-which]"))
    r.addEventListener("change", () => {
      state.which = r.value;
      state.t = 0;
      setPlayer();
    });
  $("scene-show").addEventListener("click", showNamedScene);
  $("scene-name").addEventListener("keydown", (ev) => { if (ev.key === "Enter") showNamedScene(); });
  scene.onGoalPicked = (p) => setGoal(p);
  scene.onObstacleSelected = selectObstacle;
  scene.onObstacleMoved = moveObstacle;
}

// Draws the points of an uploaded scene (GET /v1/scenes/NAME?points=N); an empty name clears them.
const SCENE_POINTS_SHOWN = 20000;
async function showNamedScene() {
  const name = $("scene-name").value.trim();
  if (!name) {
    scene.setScenePoints([]);
    $("scene-info").textContent = "";
    return;
  }
  try {
    const s = await api.scenePoints(name, SCENE_POINTS_SHOWN);
    scene.setScenePoints(s.sample);
    $("scene-info").textContent = `${s.sample.length} of ${s.points} points, version ${s.version}`;
  } catch (e) {
    scene.setScenePoints([]);
    $("scene-info").textContent = e.message;
  }
}

// "3 sections of 15.0 cm" or "2 sections of 20.0, 12.0 cm"; the same for the joints, when there are any.
function describeSections(sections) {
  const cm = (key) => {
    const v = sections.map((s) => (s[key] * 100).toFixed(1));
    return new Set(v).size === 1 ? v[0] : v.join(", ");
  };
  return `${sections.length} section${sections.length > 1 ? "s" : ""} of ${cm("L")} cm` +
    (sections.some((s) => s.sigma) ? `, joints of ${cm("sigma")} cm` : "");
}

// The robot's own roadmap: its geometry (each section's length, offsets) for drawing, its cube size, a start pose.
async function loadRobot(name) {
  api.useRobot(name);
  state.robotName = name;
  state.info = await api.roadmapInfo();
  state.robot = state.info.robot;
  state.sections = robotSections(state.robot);
  state.cubeSize = state.info.cube_size;
  scene.setRobot(state.sections);
  $("roadmap-info").textContent = `${state.info.id}: ${state.info.configurations.toLocaleString("en")} ` +
    `configurations, ${state.info.nonempty_cubes.toLocaleString("en")} cubes of ${state.cubeSize * 100} cm; ` +
    describeSections(state.sections);
  const n = state.info.configurations;
  await setStartId(n > 123456789 ? 123456789 : Math.floor(n / 3));
  setGoal(state.goal);
}

function fillRobots(list) {
  const select = $("robot");
  select.replaceChildren(...list.robots.map((r) => {
    const o = document.createElement("option");
    o.value = r.name;
    o.textContent = r.name + (r.default && r.name !== "default" ? " (default)" : "") + (r.ready ? "" : " - unready");
    o.disabled = !r.ready;
    return o;
  }));
  $("robot-row").hidden = false;
}

async function switchRobot(name) {
  setBusy("loading", "loading robot " + name);
  clearAnswers();
  await loadRobot(name);
  selectObstacle(state.selected);
  setBusy("idle", "");
}

// The store's robots and the default one's roadmap; again when the token changes.
let ticking = false;
async function connect() {
  setBusy("loading", "");
  state.robots = await api.robots();
  let name = null;
  if (state.robots) {
    fillRobots(state.robots);
    name = state.robots.default_robot;
    $("robot").value = name;
  }
  await loadRobot(name);
  selectObstacle(-1);
  setBusy("idle", "");
  if (!ticking) requestAnimationFrame(tick);
  ticking = true;
}

function cannotConnect(e) {
  const hint = e.status === 401 || e.status === 403 ? " (enter the server's token above)" : "";
  setBusy("error", "cannot reach the roadmap server: " + e.message + hint);
}

async function init() {
  wire();
  $("robot").addEventListener("change", () =>
    switchRobot($("robot").value).catch((e) => setBusy("error", "cannot load the robot: " + e.message)));
  $("token").value = api.currentToken();
  $("token").addEventListener("change", () => {
    // A field that loses the focus may report a change again: only a new token reconnects.
    if ($("token").value.trim() === api.currentToken()) return;
    api.useToken($("token").value);
    clearAnswers();
    connect().catch(cannotConnect);
  });
  await connect();
}

init().catch(cannotConnect);
