// The viewer on arms of two and four sections, each section its own geometry (the sectioned form of docs/http.md),
// in Debian's chromium (headless, WebGL through SwiftShader). The page's files come from web/ and its API from
// this file (no server): a store of two robots whose /fk answers this file computes with its own chain of the
// spec's transforms (docs/spec.md 1). Checks: the viewer's kinematics equal that chain for both robots (and the
// legacy form equals three copies of its section); the page draws one tube per section and the start pose of
// each robot; switching to the longer robot frames all of its reach; a 4-section motion plays; the arm is in the
// screenshot. Any console or page error fails the test.
//   node sections_test.mjs [--screenshot out.png]
import { chromium } from "playwright-core";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";
import { parseArgs } from "node:util";

const { values: args } = parseArgs({ options: { screenshot: { type: "string" } } });
const WEB = path.join(path.dirname(fileURLToPath(import.meta.url)), "..", "..", "web");
const ORIGIN = "http://viewer.test";

const failures = [];
function check(ok, what) {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
}

// ---- an independent chain: T_i = Rz(theta) Px(lambda) Ry(phi) Px(-lambda) Rz(-theta) Pz(sigma) Rz(gamma) ----
const mul = (A, B) => A.map((row, i) => row.map((_, j) => row.reduce((s, a, k) => s + a * B[k][j], 0)));
const rz = (t) => [[Math.cos(t), -Math.sin(t), 0, 0], [Math.sin(t), Math.cos(t), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
const ry = (t) => [[Math.cos(t), 0, Math.sin(t), 0], [0, 1, 0, 0], [-Math.sin(t), 0, Math.cos(t), 0], [0, 0, 0, 1]];
const move = (x, y, z) => [[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]];

// The section's transform at arc fraction xi; theta and phi from the lengths (docs/spec.md 1, eq. 3).
function arcTransform(s, l1, l2, xi) {
  const theta = Math.atan2(Math.sqrt(3) * l2, 2 * l1 - l2);
  const phi = (2 * Math.sqrt(l1 * l1 - l1 * l2 + l2 * l2)) / (s.r * Math.sqrt(3));
  if (phi === 0) return move(0, 0, s.L * xi);
  const lambda = s.L / phi;
  return [move(lambda, 0, 0), ry(xi * phi), move(-lambda, 0, 0), rz(-theta)].reduce(mul, rz(theta));
}

// The backbone (base, then `per` points per section), the tip and the tip frame's z axis.
function chain(sections, lengths, per = 10) {
  let base = move(0, 0, 0);
  const points = [[0, 0, 0]];
  sections.forEach((s, i) => {
    const [l1, l2] = lengths[i];
    for (let k = 1; k <= per; k++) points.push(mul(base, arcTransform(s, l1, l2, k / per)).slice(0, 3).map((r) => r[3]));
    base = [arcTransform(s, l1, l2, 1), move(0, 0, s.sigma), rz(s.gamma)].reduce(mul, base);
  });
  return { points, tip: base.slice(0, 3).map((r) => r[3]), tangent: base.slice(0, 3).map((r) => r[2]) };
}

// ---- the fake store ----
const ELLIPSE = { a: -0.5766, b: 0.5789, c: -0.5766, d: 0, e: 0, f: 0.0007 };
const section = (L, r, sigma, gamma) => ({ L, r, sigma, gamma, ellipse: { ...ELLIPSE } });
const ROBOTS = {
  two: [section(0.2, 0.014, 0.01, 0.3), section(0.12, 0.011, 0, 0)],
  four: [section(0.22, 0.013, 0.006, 0.5), section(0.19, 0.0125, 0.005, -0.8), section(0.16, 0.012, 0.004, 1.2),
         section(0.13, 0.011, 0, 0)],
};
const GRID = [-0.03, -0.015, 0.005, 0.02, 0.03];  // each section's samples: every (l1, l2) of this grid
const SAMPLES = GRID.flatMap((l1) => GRID.map((l2) => [l1, l2]));
const configurations = (name) => SAMPLES.length ** ROBOTS[name].length;

// A configuration's lengths: its id a mixed-radix number over the sections' sample counts, section 1 most significant.
function lengthsOf(name, id) {
  const out = [];
  for (let i = ROBOTS[name].length - 1; i >= 0; i--) {
    const [l1, l2] = SAMPLES[id % SAMPLES.length];
    out.unshift([l1, l2, -(l1 + l2)]);
    id = Math.floor(id / SAMPLES.length);
  }
  return out;
}

function api(method, pathname, body) {
  if (pathname === "/v1/robots")
    return { default_robot: "two", robots: Object.keys(ROBOTS).map((name) => ({
      name, default: name === "two", roadmap: "roadmap-" + name, fingerprint: "0123456789abcdef", ready: true, mapped: true })) };
  const m = pathname.match(/^\/v1\/robots\/(\w+)\/(roadmap|fk)$/);
  if (!m || !ROBOTS[m[1]]) return null;
  const [, name, what] = m, n = ROBOTS[name].length;
  if (what === "roadmap")
    return { id: "roadmap-" + name, fingerprint: "0123456789abcdef", format_version: 1, robot: { sections: ROBOTS[name] },
             discretization: { samples_per_actuator: Array(n).fill(5), length_min: Array(n).fill(-0.03),
                               length_max: Array(n).fill(0.03), cube_size: 0.02 },
             samples_per_section: Array(n).fill(SAMPLES.length), configurations: configurations(name),
             cube_size: 0.02, nonempty_cubes: 100 };
  const id = body.config.id, lengths = lengthsOf(name, id), c = chain(ROBOTS[name], lengths);
  return { id, lengths, tip: c.tip, backbone: c.points, tip_frame: { tangent: c.tangent }, roadmap: "roadmap-" + name };
}

const TYPES = { ".html": "text/html", ".js": "text/javascript", ".css": "text/css" };
async function serve(route) {
  const req = route.request(), url = new URL(req.url());
  if (url.pathname.startsWith("/v1/")) {
    const answer = api(req.method(), url.pathname, req.postData() ? JSON.parse(req.postData()) : null);
    if (!answer) console.log("unexpected request", req.method(), url.pathname);
    return route.fulfill({ status: answer ? 200 : 404, contentType: "application/json",
                           body: JSON.stringify(answer || { error: { code: "not_found", message: url.pathname } }) });
  }
  const file = path.join(WEB, url.pathname === "/" ? "index.html" : url.pathname);
  if (!file.startsWith(WEB) || !fs.existsSync(file)) return route.fulfill({ status: 404, body: "" });
  return route.fulfill({ status: 200, contentType: TYPES[path.extname(file)] || "application/octet-stream",
                         body: fs.readFileSync(file) });
}

const worst = (a, b) => Math.max(...a.flat().map((x, k) => Math.abs(x - b.flat()[k])));

// Random lengths per section within the grid's range, away from straight sections (where lambda is unbounded).
function randomLengths(n, seed) {
  let x = seed;
  const next = () => ((x = (x * 1103515245 + 12345) % 2147483648) / 2147483648) * 0.06 - 0.03;
  return Array.from({ length: n }, () => {
    let l;
    do l = [next(), next()]; while (Math.hypot(...l) < 0.004);
    return l;
  });
}

async function checkKinematics(page) {
  for (const [name, sections] of Object.entries(ROBOTS)) {
    const cases = [0, 1, 2, 3, 4, 5].map((k) => randomLengths(sections.length, 17 + 31 * k));
    cases.push(sections.map(() => [0, 0]));  // every section straight: the tip is the sum of L and sigma
    const mine = await page.evaluate(async ({ sections, cases }) => {
      const { apiBackbone, armShape } = await import("./kinematics.js");
      const partial = sections.map(({ L, r, sigma, gamma }) => ({ L, r, sigma, gamma }));  // no ellipse: defaults
      return cases.map((l) => ({ backbone: apiBackbone(l, { sections }), shape: armShape(l, { sections: partial }, 10) }));
    }, { sections, cases });
    let err = 0;
    cases.forEach((l, k) => {
      const c = chain(sections, l), m = mine[k];
      err = Math.max(err, worst(m.backbone, c.points), worst([m.shape.tip, m.shape.tangent], [c.tip, c.tangent]));
    });
    check(mine[0].backbone.length === 1 + 10 * sections.length && err < 1e-12,
          `${name}: the viewer's kinematics of ${sections.length} sections (L ${sections.map((s) => s.L).join(", ")}) ` +
          `equal the spec's chain (largest difference ${err.toExponential(2)} m)`);
  }
  const legacy = await page.evaluate(async () => {
    const { armShape, robotSections } = await import("./kinematics.js");
    const robot = { L: 0.17, r: 0.013, sigma: 0.005, gamma: 0.0524, ellipse: { a: -0.572 } };
    const l = [[0.01, -0.02], [0.025, 0.004], [-0.03, 0.011]];
    const same = JSON.stringify(armShape(l, robot)) === JSON.stringify(armShape(l, { sections: [robot, robot, robot] }));
    let refused = "";
    try { robotSections({ sections: [robot], sigma: 0 }); } catch (e) { refused = e.message; }
    return { same, copies: robotSections(robot).length, refused };
  });
  check(legacy.same && legacy.copies === 3 && legacy.refused.startsWith("robot.sigma"),
        `the legacy form is three copies of its section; sections beside a top-level field are refused (${legacy.refused})`);
}

// The arm drawn: one tube per section, neighbours in different colours, the start pose's tip where /fk puts it.
async function checkDrawn(page, name) {
  const drawn = await page.evaluate(async () => {
    const v = window.viewer, { armShape } = await import("./kinematics.js");
    const tubes = v.scene.groups.arm.children.filter((m) => m.geometry && m.geometry.type === "TubeGeometry" &&
                                                             m.material.color.getHex() !== 0x9aa3b0);
    const fk = await (await fetch(`${v.api.prefix()}/fk`, { method: "POST", headers: { "Content-Type": "application/json" },
                                                            body: JSON.stringify({ config: { id: v.state.start.id } }) })).json();
    return { tubes: tubes.map((m) => m.material.color.getHex()), shown: v.state.shown.length, info: document.getElementById("roadmap-info").textContent,
             gap: Math.max(...armShape(v.state.shown, v.state.sections).tip.map((x, k) => Math.abs(x - fk.tip[k]))) };
  });
  const n = ROBOTS[name].length;
  const apart = drawn.tubes.every((c, i) => i === 0 || c !== drawn.tubes[i - 1]);
  check(drawn.tubes.length === n && drawn.shown === n && apart && drawn.gap < 1e-12 && drawn.info.includes(`${n} sections of`),
        `${name}: ${drawn.tubes.length} section tubes drawn in ${new Set(drawn.tubes).size} colours, the start tip ` +
        `within ${drawn.gap.toExponential(1)} m of /fk (${drawn.info.split("; ")[1]})`);
}

// Every point the arm can reach on the floor and above its base is inside the view.
async function checkFramed(page, name) {
  const reach = ROBOTS[name].reduce((s, x) => s + x.L + x.sigma, 0);
  const inside = await page.evaluate((reach) => {
    const v = window.viewer.scene, rect = v.renderer.domElement.getBoundingClientRect();
    return [[reach, 0, 0], [-reach, 0, 0], [0, reach, 0], [0, -reach, 0], [0, 0, reach]].every((p) => {
      const s = v.screenPosition(p);
      return s.x > rect.left && s.x < rect.right && s.y > rect.top && s.y < rect.bottom;
    });
  }, reach);
  check(inside, `${name}: the view frames its whole reach (${reach.toFixed(3)} m)`);
}

async function checkMotion(page) {
  const err = await page.evaluate(async () => {
    const { Motion } = await import("./motion.js");
    const a = Array.from({ length: 12 }, (_, k) => 0.001 * k), b = a.map((x) => -x);
    const zero = Array(12).fill(0);
    const m = Motion.fromAnswer({ trajectory: { joint_names: [], points: [
      { t: 0, lengths: a, velocities: zero }, { t: 2, lengths: b, velocities: zero }] } });
    const at = m.at(0.5), expected = a.map((x, k) => x + 0.25 * (b[k] - x));
    return at.length === 4 && at.every((s) => s.length === 3) ? Math.max(...at.flat().map((x, k) => Math.abs(x - expected[k]))) : 1;
  });
  check(err < 1e-15, `a motion of 12 actuator lengths plays as 4 sections, linear between samples (difference ${err})`);
}

async function armPixels(page, png) {
  const box = await page.locator("#view").boundingBox();
  return page.evaluate(async ({ b64, clip }) => {
    const bmp = await createImageBitmap(await (await fetch("data:image/png;base64," + b64)).blob());
    const g = new OffscreenCanvas(bmp.width, bmp.height).getContext("2d");
    g.drawImage(bmp, 0, 0);
    const d = g.getImageData(clip.x, clip.y, clip.width, clip.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      const [r, gr, b] = [d[i], d[i + 1], d[i + 2]], max = Math.max(r, gr, b), min = Math.min(r, gr, b);
      const h = max === r && max > min ? (60 * ((gr - b) / (max - min)) + 360) % 360 : -1;
      if (max > 120 && (max - min) / max > 0.55 && h >= 20 && h <= 45) n++;
    }
    return n;
  }, { b64: png.toString("base64"), clip: box });
}

async function main() {
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), "viewer-sections-"));
  const a = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync", "--disable-extensions"];
  if (process.getuid && process.getuid() === 0) a.push("--no-sandbox");
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium", headless: true, args: a,
    viewport: { width: 1280, height: 800 } });
  const page = context.pages()[0] || (await context.newPage());
  page.setDefaultTimeout(120000);
  const errors = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push("console: " + m.text()); });
  page.on("pageerror", (e) => errors.push("page error: " + e.message));
  await page.route(ORIGIN + "/**", serve);
  try {
    await page.goto(ORIGIN + "/", { waitUntil: "load" });
    await page.waitForFunction(() => ["idle", "error"].includes(document.body.dataset.state));
    check((await page.evaluate(() => document.body.dataset.state)) === "idle", "the page loads the two-section robot");
    await checkKinematics(page);
    await checkDrawn(page, "two");
    await page.selectOption("#robot", "four");
    await page.waitForFunction(() => window.viewer.state.robotName === "four" && document.body.dataset.state === "idle");
    await checkDrawn(page, "four");
    await checkFramed(page, "four");
    await checkMotion(page);
    await page.evaluate(() => new Promise((done) => requestAnimationFrame(() => requestAnimationFrame(done))));
    const png = await page.screenshot(args.screenshot ? { path: args.screenshot } : {});
    const px = await armPixels(page, png);
    check(px > 400, `the four-section arm is in the screenshot (${px} px of its colour)`);
  } catch (e) {
    check(false, "unexpected: " + e.message);
  } finally {
    for (const e of errors) console.log(e);
    check(errors.length === 0, `no console or page errors (${errors.length})`);
    await context.close();
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
  if (failures.length) {
    console.log(`${failures.length} check(s) failed`);
    process.exit(1);
  }
}

main();
