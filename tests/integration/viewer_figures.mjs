// A viewer figure (viewer_figures.py): picks the robot in the page's selector, poses the query through the
// page's controls, plans it, shows the arm at a fraction of the motion and takes the screenshot. Fails when
// the answer is not ok, when any point of the arm, the start, the goal or the tip path is outside the 3D
// view, when the arm's colour is missing, or on any page error.
//   node viewer_figures.mjs --url URL --robot NAME --start-id N --goal x,y,z --sphere x,y,z,r
//     --at-fraction F --screenshot out.png --modules tests/browser
import { createRequire } from "node:module";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { parseArgs } from "node:util";

const { values: args } = parseArgs({ options: {
  url: { type: "string" }, robot: { type: "string" }, "start-id": { type: "string" }, goal: { type: "string" },
  sphere: { type: "string" }, "at-fraction": { type: "string" }, screenshot: { type: "string" },
  modules: { type: "string" }, width: { type: "string", default: "1440" }, height: { type: "string", default: "880" },
} });
// playwright-core as the browser test pins it (tests/browser/package-lock.json)
const { chromium } = createRequire(path.join(path.resolve(args.modules), "package.json"))("playwright-core");

const failures = [];
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
}

async function setInput(page, id, value) {
  await page.fill(`#${id}`, String(value));
  await page.dispatchEvent(`#${id}`, "change");
}

function frames(page, n) {
  return page.evaluate((n) => new Promise((done) => {
    const step = (k) => (k > 0 ? requestAnimationFrame(() => step(k - 1)) : done());
    step(n);
  }), n);
}

// Pixels of the arm's orange hue in the 3D view of the screenshot.
async function armPixels(context, png, clip) {
  const page = await context.newPage();
  const n = await page.evaluate(async ({ b64, clip }) => {
    const bmp = await createImageBitmap(await (await fetch("data:image/png;base64," + b64)).blob());
    const c = new OffscreenCanvas(bmp.width, bmp.height), g = c.getContext("2d");
    g.drawImage(bmp, 0, 0);
    const d = g.getImageData(clip.x, clip.y, clip.width, clip.height).data;
    let arm = 0;
    for (let i = 0; i < d.length; i += 4) {
      const [r, gr, b] = [d[i], d[i + 1], d[i + 2]], max = Math.max(r, gr, b), min = Math.min(r, gr, b);
      if (max !== r || max === min || max < 120 || (max - min) / max < 0.55) continue;
      const h = (60 * ((gr - b) / (max - min)) + 360) % 360;
      if (h >= 20 && h <= 45) arm++;
    }
    return arm;
  }, { b64: png.toString("base64"), clip });
  await page.close();
  return n;
}

async function main() {
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), "viewer-figures-"));
  const a = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync", "--disable-extensions"];
  if (process.getuid && process.getuid() === 0) a.push("--no-sandbox");
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium", headless: true, args: a,
    viewport: { width: Number(args.width), height: Number(args.height) } });
  const page = context.pages()[0] || (await context.newPage());
  page.setDefaultTimeout(240000);
  const errors = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push("console: " + m.text()); });
  page.on("pageerror", (e) => errors.push("page error: " + e.message));
  const idle = () => page.waitForFunction(() => document.body.dataset.state === "idle");
  try {
    await page.goto(args.url, { waitUntil: "load" });
    await idle();
    if (await page.evaluate((n) => window.viewer.state.robotName !== n, args.robot)) {
      await page.selectOption("#robot", args.robot);
      await page.waitForFunction((n) => window.viewer.state.robotName === n && document.body.dataset.state === "idle",
                                 args.robot);
    }
    await setInput(page, "start-id", args["start-id"]);
    await page.waitForFunction((id) => window.viewer.state.start.id === id, Number(args["start-id"]));
    const goal = args.goal.split(",").map(Number), sphere = args.sphere.split(",").map(Number);
    for (const [i, axis] of ["x", "y", "z"].entries()) await setInput(page, `goal-${axis}`, goal[i]);
    await page.click("#add-sphere");
    await setInput(page, "ob-radius", sphere[3]);
    await page.evaluate((c) => window.viewer.scene.onObstacleMoved(window.viewer.state.obstacles.length - 1, c),
                        sphere.slice(0, 3));
    await page.click("#plan");
    await page.waitForFunction(() => ["done", "error"].includes(document.body.dataset.state));
    const status = await page.textContent("#plan-status");
    check(status === "ok", `${args.robot}: the plan is ${status} (cost ${await page.textContent("#plan-cost")}, ` +
          `${await page.textContent("#plan-waypoints")} waypoints; IK ${await page.textContent("#ik-status")})`);
    const duration = await page.evaluate(() => Number(document.getElementById("time").max));
    await page.$eval("#time", (el, v) => { el.value = v; el.dispatchEvent(new Event("input")); },
                     Number(args["at-fraction"]) * duration);
    await frames(page, 3);
    // Every point that matters projected into the view: the arm shown, the start and goal, the whole tip path.
    const view = await page.locator("#view").boundingBox();
    const points = await page.evaluate(async (goal) => {
      const { armShape } = await import("./kinematics.js");
      const v = window.viewer, s = v.state;
      const arm = armShape(s.shown, s.sections).sections.flat();
      const start = armShape(s.startLengths, s.sections).sections.flat();
      const m = s.motions.plan, path = [];
      for (let k = 0; k <= 100; k++) path.push(armShape(m.at((m.duration * k) / 100), s.sections).tip);
      const all = [...arm, ...start, ...path, goal].map((p) => v.scene.screenPosition(p));
      return { sections: s.sections.length, all };
    }, goal);
    const margin = 4, outside = points.all.filter((p) => p.x < view.x + margin || p.x > view.x + view.width - margin ||
                                                     p.y < view.y + margin || p.y > view.y + view.height - margin);
    check(outside.length === 0, `${args.robot}: all ${points.all.length} points of the arm, start, goal and tip path ` +
          `are inside the view (${outside.length} outside)`);
    const png = await page.screenshot({ path: args.screenshot });
    const arm = await armPixels(context, png, view);
    check(arm > 400, `${args.robot}: the arm of ${points.sections} sections is drawn (${arm} px)`);
  } finally {
    check(errors.length === 0, `no page errors (${errors.join("; ")})`);
    await context.close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
  console.log(failures.length ? `${failures.length} FAILED` : "all passed", "->", args.screenshot);
  process.exit(failures.length ? 1 : 0);
}

main().catch((e) => { console.error(e); process.exit(1); });
