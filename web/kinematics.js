// Forward kinematics of docs/spec.md 1, the same closed form as src/model/kinematics.cpp, so the
// viewer can draw any configuration of a motion (not only the waypoints the server sent), for an arm of
// 1 to 5 sections, each with its own geometry. Frames are {R: row-major 3x3 as 9 numbers, p: [x, y, z]}.

const SERIES_BRANCH = 1e-3;
const MAX_SECTIONS = 5, LEGACY_SECTIONS = 3;
const MODEL_FIELDS = ["L", "r", "sigma", "gamma", "ellipse"];
const DEFAULT_SECTION = { L: 0.15, r: 0.0125, sigma: 0, gamma: 0,
                          ellipse: { a: -0.5766, b: 0.5789, c: -0.5766, d: 0, e: 0, f: 0.0007 } };

function fullSection(s) {
  const out = { ...DEFAULT_SECTION, ...s };
  out.ellipse = { ...DEFAULT_SECTION.ellipse, ...(s.ellipse || {}) };
  return out;
}

// The robot's sections, base to tip, each {L, r, sigma, gamma, ellipse}: from the sectioned form
// {sections: [...]} (fields a section omits take the defaults), from the legacy form (top-level L, r, sigma,
// gamma, ellipse: three identical sections), or an array of sections as this returns it.
export function robotSections(robot) {
  if (Array.isArray(robot)) return robot;
  if (!robot || !("sections" in robot)) {
    const one = fullSection(Object.fromEntries(MODEL_FIELDS.filter((k) => robot && k in robot).map((k) => [k, robot[k]])));
    return Array.from({ length: LEGACY_SECTIONS }, () => one);
  }
  const mixed = MODEL_FIELDS.find((k) => k in robot);
  if (mixed) throw new Error(`robot.${mixed}: a robot with sections has no top-level ${MODEL_FIELDS.join("/")}`);
  const s = robot.sections;
  if (!Array.isArray(s) || s.length < 1 || s.length > MAX_SECTIONS)
    throw new Error(`robot.sections must hold 1 to ${MAX_SECTIONS} sections`);
  return s.map(fullSection);
}

export function arcFromLengths(l1, l2, r) {
  return {
    theta: Math.atan2(Math.sqrt(3) * l2, 2 * l1 - l2),
    phi: (2 * Math.sqrt(l1 * l1 - l1 * l2 + l2 * l2)) / (r * Math.sqrt(3)),
  };
}

function versineOverX(x) {
  if (Math.abs(x) < SERIES_BRANCH) {
    const x2 = x * x;
    return x * (0.5 - x2 * (1 / 24 - x2 / 720));
  }
  const s = Math.sin(0.5 * x);
  return (2 * s * s) / x;
}

function sincX(x) {
  if (Math.abs(x) < SERIES_BRANCH) {
    const x2 = x * x;
    return 1 - x2 * (1 / 6 - x2 * (1 / 120 - x2 / 5040));
  }
  return Math.sin(x) / x;
}

// A point of the section at arc fraction xi, in the section's base frame.
export function sectionPoint(arc, L, xi) {
  const a = xi * arc.phi;
  const radial = L * xi * versineOverX(a);
  return [radial * Math.cos(arc.theta), radial * Math.sin(arc.theta), L * xi * sincX(a)];
}

function sectionFrame(arc, section, withJoint) {
  const c = Math.cos(arc.theta), s = Math.sin(arc.theta);
  const a = arc.phi, ca = Math.cos(a), sa = Math.sin(a);
  const half = Math.sin(0.5 * a);
  const cam1 = -2 * half * half;  // cos(a) - 1 without cancellation
  let R = [1 + c * c * cam1, c * s * cam1, c * sa,
           c * s * cam1, 1 + s * s * cam1, s * sa,
           -c * sa, -s * sa, ca];
  const p = sectionPoint(arc, section.L, 1);
  if (withJoint) {
    p[0] += section.sigma * R[2]; p[1] += section.sigma * R[5]; p[2] += section.sigma * R[8];
    if (section.gamma) {
      const cg = Math.cos(section.gamma), sg = Math.sin(section.gamma);
      R = mul(R, [cg, -sg, 0, sg, cg, 0, 0, 0, 1]);
    }
  }
  return { R, p };
}

function mul(A, B) {
  const C = new Array(9);
  for (let i = 0; i < 3; i++)
    for (let j = 0; j < 3; j++)
      C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
  return C;
}

function apply(f, v) {
  const R = f.R;
  return [f.p[0] + R[0] * v[0] + R[1] * v[1] + R[2] * v[2],
          f.p[1] + R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
          f.p[2] + R[6] * v[0] + R[7] * v[1] + R[8] * v[2]];
}

function compose(a, b) {
  return { R: mul(a.R, b.R), p: apply(a, b.p) };
}

const WORLD = { R: [1, 0, 0, 0, 1, 0, 0, 0, 1], p: [0, 0, 0] };

// lengths: one [l1, l2(, l3)] per section; robot: either form, or robotSections' array. Returns per section
// its backbone points (perSection + 1, from its base), the straight joint segments after sections whose sigma
// is positive, the tip and the tip tangent (the z axis of the tip frame, where the tip points: docs/spec.md 12.4).
export function armShape(lengths, robot, perSection = 16) {
  const geometry = robotSections(robot);
  if (lengths.length !== geometry.length)
    throw new Error(`a configuration of ${lengths.length} sections for a robot of ${geometry.length}`);
  const sections = [], joints = [];
  let base = WORLD;
  geometry.forEach((section, i) => {
    const arc = arcFromLengths(lengths[i][0], lengths[i][1], section.r);
    const pts = [];
    for (let k = 0; k <= perSection; k++) pts.push(apply(base, sectionPoint(arc, section.L, k / perSection)));
    sections.push(pts);
    const next = compose(base, sectionFrame(arc, section, true));
    if (section.sigma > 0) joints.push([pts[perSection], next.p]);
    base = next;
  });
  return { sections, joints, tip: base.p, tangent: [base.R[2], base.R[5], base.R[8]] };
}

// The 1 + 10 n points of the API's backbone (base, then 10 per section), for comparison with /v1/fk.
export function apiBackbone(lengths, robot) {
  const shape = armShape(lengths, robot, 10);
  const pts = [[0, 0, 0]];
  for (const s of shape.sections) pts.push(...s.slice(1));
  return pts;
}
