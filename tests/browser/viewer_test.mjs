// Drives Debian's chromium (headless, WebGL through SwiftShader) against a running roadmap-server:
// loads the viewer, checks its kinematics against /v1/fk, adds, edits and drags every obstacle kind, poses a
// query through the page's own controls, plays it, and checks a screenshot. Any console error or page error
// fails the test.
//   node viewer_test.mjs --url http://127.0.0.1:PORT/ --start-id N --goal x,y,z [--sphere x,y,z,r]
//     [--box x,y,z,hx,hy,hz,yaw,pitch] [--capsule x,y,z,length,r,yaw,pitch] [--cloud x,y,z,extent,count,r]
//     --screenshot out.png [--switch-robot NAME --robot-screenshot out2.png]
// With --switch-robot it then picks robot NAME in the page's robot selector and checks that the page draws
// that robot's own geometry (its /v1/robots/NAME/roadmap and /fk), asks its routes only, and answers a query.
// With --token the server has access control: the page must be refused, then work once the token is entered
// in its token field, and keep it in sessionStorage (a reload needs no second entry).
import { chromium } from "playwright-core";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { parseArgs } from "node:util";

const { values: args } = parseArgs({ options: {
  url: { type: "string" }, "start-id": { type: "string" }, goal: { type: "string" },
  sphere: { type: "string" }, box: { type: "string" }, capsule: { type: "string" }, cloud: { type: "string" },
  refine: { type: "string", default: "cubes" },
  screenshot: { type: "string" }, width: { type: "string", default: "1440" }, height: { type: "string", default: "880" },
  "at-fraction": { type: "string", default: "0.55" },
  "switch-robot": { type: "string" }, "robot-screenshot": { type: "string" }, token: { type: "string" },
} });

const failures = [];
const t0 = Date.now();
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${((Date.now() - t0) / 1000).toFixed(1).padStart(5)} s  ${what}`);
  if (!ok) failures.push(what);
}

function chromiumArgs() {
  const a = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync", "--disable-quic",
             "--disable-default-apps", "--disable-extensions"];
  if (process.getuid && process.getuid() === 0) a.push("--no-sandbox");  // chromium refuses root with its sandbox
  return a;
}

async function setInput(page, id, value) {
  await page.fill(`#${id}`, String(value));
  await page.dispatchEvent(`#${id}`, "change");
}

// The test's own API calls send the page's token as the page does.
async function defineHeaders(page) {
  await page.waitForFunction(() => window.viewer && window.viewer.api);
  await page.evaluate(() => {
    window.viewer.headers = () => {
      const t = window.viewer.api.currentToken();
      return t ? { "Content-Type": "application/json", Authorization: "Bearer " + t } : { "Content-Type": "application/json" };
    };
  });
}

// Resolves after n animation frames of the page: a render requested before has been drawn, and the viewer's
// ticks of those frames have run.
function frames(page, n) {
  return page.evaluate((n) => new Promise((done) => {
    const step = (k) => (k > 0 ? requestAnimationFrame(() => step(k - 1)) : done());
    step(n);
  }), n);
}

async function waitState(page, wanted, timeout) {
  await page.waitForFunction((w) => w.includes(document.body.dataset.state), wanted, { timeout });
  return page.evaluate(() => document.body.dataset.state);
}

// The viewer draws with its own JavaScript kinematics; they must agree with the server's C++ ones, for the
// robot the page shows (its routes).
async function checkKinematics(page) {
  const err = await page.evaluate(async () => {
    const { apiBackbone, armShape } = await import("./kinematics.js");
    const n = window.viewer.state.info.configurations;
    let worst = 0;
    for (let k = 0; k < 8; k++) {
      const id = Math.floor(((k + 0.5) / 8) * n);
      const res = await fetch(window.viewer.api.prefix() + "/fk", { method: "POST", headers: window.viewer.headers(),
                                           body: JSON.stringify({ config: { id } }) });
      const fk = await res.json();
      const mine = apiBackbone(fk.lengths, window.viewer.state.robot);
      fk.backbone.forEach((p, i) => p.forEach((x, j) => (worst = Math.max(worst, Math.abs(x - mine[i][j])))));
      const tangent = armShape(fk.lengths, window.viewer.state.robot).tangent;
      fk.tip_frame.tangent.forEach((x, j) => (worst = Math.max(worst, Math.abs(x - tangent[j]))));
    }
    return worst;
  });
  check(err < 1e-9, `viewer kinematics match /v1/fk backbones and tip tangents (largest difference ${err.toExponential(2)})`);
}

async function checkGoalPicking(page) {
  const before = await page.evaluate(() => [...window.viewer.state.goal]);
  await page.click("#goal-pick");
  const box = await page.locator("#view canvas").boundingBox();
  const target = await page.evaluate((g) => window.viewer.scene.screenPosition([g[0] + 0.1, g[1] - 0.05, g[2]]), before);
  await page.mouse.click(target.x, target.y);
  await page.click("#goal-pick");
  const after = await page.evaluate(() => [...window.viewer.state.goal]);
  const inCanvas = target.x > box.x && target.x < box.x + box.width;
  check(inCanvas && Math.abs(after[0] - before[0] - 0.1) < 0.003 && Math.abs(after[1] - before[1] + 0.05) < 0.003 &&
        after[2] === before[2], `a click on the plane moves the goal there (${after.map((x) => x.toFixed(3))})`);
}

const obstacleCount = (page) => page.evaluate(() => window.viewer.state.obstacles.length);

// Adds one obstacle of `kind` with the page's button, drags it with the mouse, edits a size, deletes it.
async function checkObstacleControls(page, kind) {
  await page.click(`#add-${kind}`);
  const c = await page.evaluate(() => [...window.viewer.state.obstacles.at(-1).center]);
  const p = await page.evaluate((c) => window.viewer.scene.screenPosition(c), c);
  await page.mouse.move(p.x, p.y);
  await page.mouse.down();
  await page.mouse.move(p.x + 40, p.y - 10, { steps: 5 });
  await page.mouse.up();
  const moved = await page.evaluate(() => [...window.viewer.state.obstacles.at(-1).center]);
  const d = Math.hypot(...moved.map((x, i) => x - c[i]));
  check(d > 0.005, `dragging the ${kind} moves it (${(d * 100).toFixed(1)} cm)`);
  const field = { sphere: "radius", box: "hx", capsule: "length", points: "extent" }[kind];
  const before = await page.evaluate(() => JSON.stringify(window.viewer.toApi(window.viewer.state.obstacles.at(-1))));
  await setInput(page, `ob-${field}`, 0.033);
  const after = await page.evaluate(() => window.viewer.toApi(window.viewer.state.obstacles.at(-1)));
  const visible = await page.isVisible(`#ob-${field}`);
  check(visible && JSON.stringify(after) !== before && Math.abs(sizeOf(kind, after) - 0.033) < 5e-4,
        `the ${kind}'s ${field} field edits it (${sizeOf(kind, after).toFixed(4)})`);
  if (kind === "box") await checkBoxRotation(page);
  await page.click("#obstacle-delete");
  check((await obstacleCount(page)) === 0, `delete removes the ${kind}`);
}

// What the size fields of checkObstacleControls set, read back from the API form the server gets.
function sizeOf(kind, o) {
  if (kind === "sphere") return o.radius;
  if (kind === "box") return o.half_extents[0];
  if (kind === "capsule") return Math.hypot(...o.b.map((x, k) => x - o.a[k]));
  const c = [0, 1, 2].map((k) => o.points.reduce((s, p) => s + p[k], 0) / o.points.length);
  return Math.max(...o.points.map((p) => Math.hypot(...p.map((x, k) => x - c[k]))));
}

// The box is drawn with the rotation it is sent with (not axis-aligned).
async function checkBoxRotation(page) {
  await setInput(page, "ob-yaw", 35);
  await setInput(page, "ob-pitch", 20);
  const { api, drawn } = await page.evaluate(() => {
    const v = window.viewer, i = v.state.obstacles.length - 1;
    const mesh = v.scene.groups.obstacles.children.find((m) => m.userData.index === i);
    return { api: v.toApi(v.state.obstacles[i]).rotation, drawn: mesh.quaternion.toArray() };  // [x, y, z, w]
  });
  const n = Math.hypot(...api), q = [api[1], api[2], api[3], api[0]].map((x) => x / n);
  const sameRotation = Math.abs(q.reduce((s, x, k) => s + x * drawn[k], 0)) > 1 - 1e-9;
  check(sameRotation && Math.abs(q[3]) < 0.99, `the box is drawn rotated by its quaternion ${JSON.stringify(api)}`);
}

// The query's obstacles through the page's controls: add, sizes, then moved where the query wants them
// (the drag callback; checkObstacleControls drags with the mouse).
async function addQueryObstacles(page) {
  const num = (s) => s.split(",").map(Number);
  const place = (c) => page.evaluate((c) => window.viewer.scene.onObstacleMoved(window.viewer.state.obstacles.length - 1, c),
                                     c);
  const specs = [
    ["sphere", args.sphere, (v) => ({ radius: v[3] })],
    ["box", args.box, (v) => ({ hx: v[3], hy: v[4], hz: v[5], yaw: v[6], pitch: v[7] })],
    ["capsule", args.capsule, (v) => ({ length: v[3], radius: v[4], yaw: v[5], pitch: v[6] })],
    ["points", args.cloud, (v) => ({ extent: v[3], count: v[4], radius: v[5] })],
  ];
  for (const [kind, spec, fields] of specs) {
    if (!spec) continue;
    const v = num(spec);
    await page.click(`#add-${kind}`);
    for (const [key, value] of Object.entries(fields(v))) await setInput(page, `ob-${key}`, value);
    await place(v.slice(0, 3));
  }
  const kinds = await page.evaluate(() => window.viewer.state.obstacles.map((o) => o.type).join(", "));
  console.log(`the query's obstacles: ${kinds}`);
  if (args.sphere) {  // a row of the list selects its obstacle and shows its sizes
    await page.click("#obstacle-list .obstacle >> nth=0");
    const selected = await page.evaluate(() => window.viewer.state.selected);
    const r = Number(await page.inputValue("#ob-radius"));
    check(selected === 0 && r === num(args.sphere)[3] && !(await page.isVisible("#ob-hx")),
          `a click on the list selects the sphere (r ${r} shown, box fields hidden)`);
  }
}

async function poseQuery(page) {
  await setInput(page, "start-id", args["start-id"]);
  await page.waitForFunction((id) => window.viewer.state.start.id === id, Number(args["start-id"]));
  const goal = args.goal.split(",").map(Number);
  for (const kind of ["sphere", "box", "capsule", "points"]) await checkObstacleControls(page, kind);
  await checkGoalPicking(page);
  for (const [i, axis] of ["x", "y", "z"].entries()) await setInput(page, `goal-${axis}`, goal[i]);
  await addQueryObstacles(page);
  await page.selectOption("#refine", args.refine);
  await page.click("#plan");
}

async function checkPlayback(page) {
  const label = () => page.textContent("#time-label");
  const duration = Number((await label()).split("/")[1].trim().split(" ")[0]);
  check(duration > 0, `the motion has a duration (${duration} s)`);
  const setSlider = (v) => page.$eval("#time", (el, v) => { el.value = v; el.dispatchEvent(new Event("input")); }, v);
  await setSlider(0);  // stops the autoplay at the start
  await page.click("#play");
  await page.waitForFunction(() => window.viewer.state.t > 0.2);
  await page.click("#play");
  const t1 = await page.evaluate(() => window.viewer.state.t);
  await frames(page, 10);  // ten ticks while paused
  const t2 = await page.evaluate(() => window.viewer.state.t);
  check(t1 > 0.2 && t2 === t1, `play advances the time (${t1.toFixed(2)} s), pause holds it`);
  const at = Number(args["at-fraction"]) * duration;
  await setSlider(at);
  const t3 = await page.evaluate(() => window.viewer.state.t);
  check(Math.abs(t3 - at) < 0.01, `the slider sets the time (${t3.toFixed(2)} s)`);
  const named = await page.evaluate(() => ({ scene: window.viewer.state.answers.plan.scene,
                                             obstacles: window.viewer.state.obstacles.length }));
  check(!named.obstacles || (named.scene && named.scene.name.startsWith("viewer-")),
        `the page's obstacles went up once as its scene and the plan named it (${JSON.stringify(named.scene)})`);
  const { answer, shown } = await page.evaluate(() => ({ answer: window.viewer.state.answers.plan,
                                                          shown: window.viewer.state.shown }));
  const expected = poseAt(answer, t3);
  const err = Math.max(...shown.flat().map((x, k) => Math.abs(x - expected[k])));
  check(err < 1e-12, `the arm shown at ${t3.toFixed(2)} s is the answer's ${answer.trajectory ? "trajectory" :
        "waypoints at uniform timing"} there (difference ${err.toExponential(1)} m)`);
}

// The nine lengths of an answer at time t: its trajectory, else its waypoints at uniform timing (0.25 s a
// step, at most 10 s in all), linear in between (docs/viewer.md).
function poseAt(answer, t) {
  let times, samples;
  if (answer.trajectory) {
    times = answer.trajectory.points.map((p) => p.t);
    samples = answer.trajectory.points.map((p) => p.lengths);
  } else {
    const n = answer.waypoints.length, step = Math.min(0.25, 10 / Math.max(n - 1, 1));
    times = answer.waypoints.map((_, i) => i * step);
    samples = answer.waypoints.map((w) => w.lengths.flat());
  }
  let i = 1;
  while (i < times.length - 1 && times[i] < t) i++;
  const u = Math.min(1, Math.max(0, (t - times[i - 1]) / (times[i] - times[i - 1])));
  return samples[i - 1].map((x, k) => x + u * (samples[i][k] - x));
}

// Counts colour classes of the canvas region of a PNG, decoded by the browser itself.
// A depth frame uploaded raw (a 24x18 wall 30 cm above the base, seen from above) is drawn through the
// scene control: the page asks for its points and shows how many it drew.
async function checkNamedScene(page) {
  const put = await page.evaluate(async () => {
    const w = 24, h = 18, depth = new Uint16Array(w * h).fill(400);
    const meta = { depth_image: { width: w, height: h, fx: 60, fy: 60, cx: 11.5, cy: 8.5, encoding: "uint16",
                                  pose: { position: [0.05, 0.05, 0.7], orientation: [0, 1, 0, 0] } }, radius: 0.004 };
    const headers = Object.assign(window.viewer.headers(), { "Content-Type": "application/octet-stream",
                                                             "Scene-Source": JSON.stringify(meta) });
    const res = await fetch(`${window.viewer.api.prefix()}/scenes/viewer-depth`, { method: "PUT", headers,
                                                                                  body: new Uint8Array(depth.buffer) });
    return { status: res.status, body: await res.json() };
  });
  check(put.status === 201 && put.body.points === 24 * 18, `a raw depth frame uploads as a scene (${JSON.stringify(put)})`);
  await page.fill("#scene-name", "viewer-depth");
  await page.click("#scene-show");
  await page.waitForFunction(() => document.getElementById("scene-info").textContent.includes("points"), null,
                             { timeout: 60000 });
  const info = await page.textContent("#scene-info");
  const drawn = await page.evaluate(() => window.viewer.scene.groups.scenePoints.children.reduce(
    (n, c) => n + c.geometry.getAttribute("position").count, 0));
  check(info.startsWith(`${24 * 18} of ${24 * 18} points`) && drawn === 24 * 18,
        `the scene control draws the named scene's points (${info}; ${drawn} drawn)`);
  await page.fill("#scene-name", "");
  await page.click("#scene-show");
}

async function pixelCensus(browser, png, clip) {
  const page = await browser.newPage();
  const result = await page.evaluate(async ({ b64, clip }) => {
    const blob = await (await fetch("data:image/png;base64," + b64)).blob();
    const bmp = await createImageBitmap(blob);
    const c = new OffscreenCanvas(bmp.width, bmp.height);
    const g = c.getContext("2d");
    g.drawImage(bmp, 0, 0);
    const d = g.getImageData(clip.x, clip.y, clip.width, clip.height).data;
    const counts = { total: d.length / 4, background: 0, arm: 0, path: 0, ik: 0, sphere: 0, box: 0, capsule: 0,
                     points: 0, goal: 0 };
    for (let i = 0; i < d.length; i += 4) {
      const [r, gr, b] = [d[i], d[i + 1], d[i + 2]];
      const max = Math.max(r, gr, b), min = Math.min(r, gr, b), s = max ? (max - min) / max : 0;
      let h = 0;
      if (max > min) {
        if (max === r) h = (60 * ((gr - b) / (max - min)) + 360) % 360;
        else if (max === gr) h = 60 * ((b - r) / (max - min)) + 120;
        else h = 60 * ((r - gr) / (max - min)) + 240;
      }
      if (Math.abs(r - 0x11) + Math.abs(gr - 0x15) + Math.abs(b - 0x1c) < 6) counts.background++;
      if (s > 0.55 && max > 120 && h >= 20 && h <= 45) counts.arm++;
      if (s > 0.6 && max > 150 && h >= 185 && h <= 205) counts.path++;
      if (s > 0.35 && max > 150 && h >= 255 && h <= 280) counts.ik++;
      if (s > 0.4 && max > 110 && (h >= 350 || h <= 8)) counts.sphere++;
      if (s > 0.4 && max > 110 && h >= 300 && h <= 325) counts.box++;
      if (s > 0.25 && max > 110 && h >= 52 && h <= 68) counts.capsule++;  // lit yellow comes out pale
      if (s > 0.4 && max > 110 && h >= 72 && h <= 100) counts.points++;
      if (s > 0.5 && max > 150 && h >= 135 && h <= 160) counts.goal++;
    }
    return counts;
  }, { b64: png.toString("base64"), clip });
  await page.close();
  return result;
}

// Picks another robot in the selector: the page must load that robot's roadmap, draw its arm from its own
// geometry, send its queries to its own routes and show their answers.
async function checkRobotSwitch(page, context, name, asked) {
  const options = await page.$$eval("#robot option", (os) => os.map((o) => o.value));
  check(options.includes(name) && options.length >= 2, `the robot selector lists the store's robots (${options.join(", ")})`);
  // The section lengths as the page reads them from either form of the robot.
  const before = await page.evaluate(() => ({ L: window.viewer.state.sections.map((s) => s.L).join(", "),
                                              id: window.viewer.state.info.id }));
  asked.length = 0;
  await page.selectOption("#robot", name);
  await page.waitForFunction((n) => window.viewer.state.robotName === n && document.body.dataset.state === "idle", name);
  const own = await page.evaluate(async (n) => (await fetch(`/v1/robots/${n}/roadmap`, { headers: window.viewer.headers() })).json(), name);
  const shown = await page.evaluate(() => ({ robot: window.viewer.state.robot, id: window.viewer.state.info.id,
                                              cube: window.viewer.state.cubeSize,
                                              L: window.viewer.state.sections.map((s) => s.L).join(", ") }));
  check(shown.id === own.id && shown.id !== before.id && JSON.stringify(shown.robot) === JSON.stringify(own.robot) &&
        shown.cube === own.cube_size && shown.L !== before.L,
        `switching to ${name} loads its own roadmap ${own.id} (sections of ${shown.L} m, before ${before.L} m)`);
  await checkKinematics(page);
  // The arm drawn is the start pose of this robot: its tip where this robot's /fk puts it.
  const tipGap = await page.evaluate(async (n) => {
    const v = window.viewer, s = v.state.start;
    const fk = await (await fetch(`/v1/robots/${n}/fk`, { method: "POST", headers: window.viewer.headers(),
                                                          body: JSON.stringify({ config: { id: s.id } }) })).json();
    const { armShape } = await import("./kinematics.js");
    const tip = armShape(v.state.shown, v.state.robot).tip;
    return Math.max(...tip.map((x, k) => Math.abs(x - fk.tip[k])));
  }, name);
  check(tipGap < 1e-9, `the arm shown is ${name}'s start pose (tip within ${tipGap.toExponential(1)} m of its /fk)`);
  await page.click("#plan");
  const state = await waitState(page, ["done", "error"], 240000);
  const answer = await page.evaluate(() => window.viewer.state.answers.plan);
  check(state === "done" && answer && answer.roadmap === own.id,
        `${name}'s query is answered from its roadmap (status ${answer && answer.status})`);
  const elsewhere = asked.filter((u) => u.startsWith("/v1/") && !u.startsWith(`/v1/robots/${name}/`));
  check(elsewhere.length === 0 && asked.length > 0,
        `after the switch the page asks only ${name}'s routes (${asked.length} requests, others: ${elsewhere.join(", ")})`);
  await frames(page, 2);
  const png = await page.screenshot({ path: args["robot-screenshot"] });
  const census = await pixelCensus(context, png, await page.locator("#view").boundingBox());
  console.log(`pixel census after switching to ${name}:`, JSON.stringify(census));
  check(census.arm > 400, `${name}'s arm is drawn (${census.arm} px)`);
}

async function main() {
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), "viewer-chromium-"));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium", headless: true, args: chromiumArgs(),
    viewport: { width: Number(args.width), height: Number(args.height) } });
  const page = context.pages()[0] || (await context.newPage());
  page.setDefaultTimeout(120000);  // software WebGL on a shared, loaded machine is slow
  const errors = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push("console: " + m.text()); });
  page.on("pageerror", (e) => errors.push("page error: " + e.message));
  page.on("requestfailed", (r) => errors.push("request failed: " + r.url()));
  const asked = [];  // the API paths the page requests
  page.on("request", (r) => { const u = new URL(r.url()); if (u.pathname.startsWith("/v1/")) asked.push(u.pathname); });
  try {
    await page.goto(args.url, { waitUntil: "load", timeout: 240000 });
    await defineHeaders(page);
    if (args.token) {
      check((await waitState(page, ["idle", "error"], 240000)) === "error" &&
            (await page.textContent("#message")).includes("token"), "without its token the page says it needs one");
      await setInput(page, "token", args.token);
    }
    check((await waitState(page, ["idle", "error"], 240000)) === "idle", "the page loads the roadmap and the start pose");
    check(await page.evaluate(() => !!document.querySelector("#view canvas").getContext("webgl2")), "WebGL 2 is available");
    await checkKinematics(page);
    await poseQuery(page);
    const state = await waitState(page, ["done", "error"], 240000);
    check(state === "done", `the query is answered (${await page.textContent("#message")})`);
    const planStatus = await page.textContent("#plan-status"), ikStatus = await page.textContent("#ik-status");
    check(planStatus === "ok", `the roadmap answer is shown (status ${planStatus}, cost ${await page.textContent("#plan-cost")})`);
    check(ikStatus !== "-", `the IK answer is shown beside it (status ${ikStatus})`);
    await checkPlayback(page);
    await frames(page, 2);
    const png = await page.screenshot({ path: args.screenshot });
    const box = await page.locator("#view").boundingBox();
    const census = await pixelCensus(context, png, box);
    console.log("pixel census of the 3D view:", JSON.stringify(census));
    check(census.background < 0.97 * census.total, "the canvas is not blank");
    check(census.arm > 400, `the arm's colour is present (${census.arm} px)`);
    check(census.path > 150, `the roadmap path's colour is present (${census.path} px)`);
    check(census.goal > 20, `the goal's colour is present (${census.goal} px)`);
    const kinds = { sphere: args.sphere, box: args.box, capsule: args.capsule, points: args.cloud };
    for (const [kind, given] of Object.entries(kinds))
      if (given) check(census[kind] > 800, `the ${kind}'s colour is present (${census[kind]} px)`);
    await checkNamedScene(page);
    if (args["switch-robot"]) await checkRobotSwitch(page, context, args["switch-robot"], asked);
    if (args.token) {
      await page.reload({ waitUntil: "load" });
      await defineHeaders(page);
      check((await waitState(page, ["idle", "error"], 240000)) === "idle" &&
            (await page.evaluate(() => sessionStorage.getItem("roadmap-token"))) === args.token,
            "the token is kept in sessionStorage: a reload needs no second entry");
    }
  } catch (e) {
    check(false, "unexpected: " + e.message);
  } finally {
    // A server without options.refine or options.trajectory refuses them (400) and the page asks again
    // without; the browser logs each such refusal, and the page counts them. Nothing else is excused.
    const excused = await page.evaluate(() => window.viewer.state.refusedOnPurpose).catch(() => 0);
    const refusal = /^console: Failed to load resource: the server responded with a status of 400/;
    const refusals = errors.filter((e) => refusal.test(e)).length;
    // With --token: the one refusal before the token is entered.
    const unauthorized = /^console: Failed to load resource: the server responded with a status of 401/;
    const unauthorizedCount = errors.filter((e) => unauthorized.test(e)).length;
    if (args.token) check(unauthorizedCount === 1, `one 401 before the token is entered (${unauthorizedCount})`);
    const others = errors.filter((e) => !refusal.test(e) && !(args.token && unauthorized.test(e)));
    for (const e of errors) console.log(e);
    if (excused) console.log(`the page retried ${excused} request(s) without an option this server lacks`);
    check(others.length === 0 && refusals <= excused,
          `no console or page errors (${others.length} others, ${refusals} refusals, ${excused} of them the page's fallback)`);
    await context.close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
  if (failures.length) {
    console.log(`${failures.length} check(s) failed`);
    process.exit(1);
  }
}

main();
