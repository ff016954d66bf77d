// Drives Debian's chromium (headless, WebGL through SwiftShader) against a running roadmap-server:
// loads the viewer, checks its kinematics against /v1/fk, poses a query through the page's own controls,
// plays it, and checks a screenshot. Any console error or page error fails the test.
//   node viewer_test.mjs --url http://127.0.0.1:PORT/ --start-id N --goal x,y,z [--sphere] --screenshot out.png
import { chromium } from "playwright-core";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { parseArgs } from "node:util";

const { values: args } = parseArgs({ options: {
  url: { type: "string" }, "start-id": { type: "string" }, goal: { type: "string" },
  sphere: { type: "string" }, refine: { type: "string", default: "cubes" },
  screenshot: { type: "string" }, width: { type: "string", default: "1440" }, height: { type: "string", default: "880" },
  "at-fraction": { type: "string", default: "0.55" },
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

async function waitState(page, wanted, timeout) {
  await page.waitForFunction((w) => w.includes(document.body.dataset.state), wanted, { timeout });
  return page.evaluate(() => document.body.dataset.state);
}

// The viewer draws with its own JavaScript kinematics; they must agree with the server's C++ ones.
async function checkKinematics(page) {
  const err = await page.evaluate(async () => {
    const { apiBackbone } = await import("./kinematics.js");
    const n = window.viewer.state.info.configurations;
    let worst = 0;
    for (let k = 0; k < 8; k++) {
      const id = Math.floor(((k + 0.5) / 8) * n);
      const res = await fetch("/v1/fk", { method: "POST", headers: { "Content-Type": "application/json" },
                                           body: JSON.stringify({ config: { id } }) });
      const fk = await res.json();
      const mine = apiBackbone(fk.lengths, window.viewer.state.robot);
      fk.backbone.forEach((p, i) => p.forEach((x, j) => (worst = Math.max(worst, Math.abs(x - mine[i][j])))));
    }
    return worst;
  });
  check(err < 1e-9, `viewer kinematics match /v1/fk backbones (largest difference ${err.toExponential(2)} m)`);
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

async function checkSphereDrag(page) {
  const c = await page.evaluate(() => [...window.viewer.state.obstacles.at(-1).center]);
  const p = await page.evaluate((c) => window.viewer.scene.screenPosition(c), c);
  await page.mouse.move(p.x, p.y);
  await page.mouse.down();
  await page.mouse.move(p.x + 40, p.y - 10, { steps: 5 });
  await page.mouse.up();
  const moved = await page.evaluate(() => [...window.viewer.state.obstacles.at(-1).center]);
  const d = Math.hypot(...moved.map((x, i) => x - c[i]));
  check(d > 0.005, `dragging the sphere moves it (${(d * 100).toFixed(1)} cm)`);
  return moved;
}

async function poseQuery(page) {
  await setInput(page, "start-id", args["start-id"]);
  await page.waitForFunction((id) => window.viewer.state.start.id === id, Number(args["start-id"]));
  const goal = args.goal.split(",").map(Number);
  if (args.sphere) {
    await page.click("#sphere-add");
    await checkSphereDrag(page);
  }
  await checkGoalPicking(page);
  for (const [i, axis] of ["x", "y", "z"].entries()) await setInput(page, `goal-${axis}`, goal[i]);
  if (args.sphere) {
    // The dragged sphere is put where the query wants it, through its own controls: delete, add, radius.
    const [x, y, z, r] = args.sphere.split(",").map(Number);
    await page.click("#sphere-delete");
    await setInput(page, "sphere-radius", r);
    await page.click("#sphere-add");
    await page.evaluate(([x, y, z]) => window.viewer.scene.onSphereMoved(0, [x, y, z]), [x, y, z]);
  }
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
  await page.waitForTimeout(600);
  await page.click("#play");
  const t1 = await page.evaluate(() => window.viewer.state.t);
  await page.waitForTimeout(300);
  const t2 = await page.evaluate(() => window.viewer.state.t);
  check(t1 > 0.2 && t2 === t1, `play advances the time (${t1.toFixed(2)} s), pause holds it`);
  const at = Number(args["at-fraction"]) * duration;
  await setSlider(at);
  const t3 = await page.evaluate(() => window.viewer.state.t);
  check(Math.abs(t3 - at) < 0.01, `the slider sets the time (${t3.toFixed(2)} s)`);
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
async function pixelCensus(browser, png, clip) {
  const page = await browser.newPage();
  const result = await page.evaluate(async ({ b64, clip }) => {
    const blob = await (await fetch("data:image/png;base64," + b64)).blob();
    const bmp = await createImageBitmap(blob);
    const c = new OffscreenCanvas(bmp.width, bmp.height);
    const g = c.getContext("2d");
    g.drawImage(bmp, 0, 0);
    const d = g.getImageData(clip.x, clip.y, clip.width, clip.height).data;
    const counts = { total: d.length / 4, background: 0, arm: 0, path: 0, ik: 0, obstacle: 0, goal: 0 };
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
      if (s > 0.4 && max > 110 && (h >= 350 || h <= 8)) counts.obstacle++;
      if (s > 0.5 && max > 150 && h >= 135 && h <= 160) counts.goal++;
    }
    return counts;
  }, { b64: png.toString("base64"), clip });
  await page.close();
  return result;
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
  try {
    await page.goto(args.url, { waitUntil: "load", timeout: 240000 });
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
    await page.waitForTimeout(300);
    const png = await page.screenshot({ path: args.screenshot });
    const box = await page.locator("#view").boundingBox();
    const census = await pixelCensus(context, png, box);
    console.log("pixel census of the 3D view:", JSON.stringify(census));
    check(census.background < 0.97 * census.total, "the canvas is not blank");
    check(census.arm > 400, `the arm's colour is present (${census.arm} px)`);
    check(census.path > 150, `the roadmap path's colour is present (${census.path} px)`);
    check(census.goal > 20, `the goal's colour is present (${census.goal} px)`);
    if (args.sphere) check(census.obstacle > 400, `the obstacle's colour is present (${census.obstacle} px)`);
  } catch (e) {
    check(false, "unexpected: " + e.message);
  } finally {
    // A server without options.refine or options.trajectory refuses them (400) and the page asks again
    // without; the browser logs each such refusal, and the page counts them. Nothing else is excused.
    const excused = await page.evaluate(() => window.viewer.state.refusedOnPurpose).catch(() => 0);
    const refusal = /^console: Failed to load resource: the server responded with a status of 400/;
    const refusals = errors.filter((e) => refusal.test(e)).length;
    const others = errors.filter((e) => !refusal.test(e));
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
