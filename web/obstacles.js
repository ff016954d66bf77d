// The viewer's obstacles: what the panel edits (a centre the mouse drags, plus sizes per kind) and the API
// obstacle each one is sent as (docs/http.md, "Obstacles"). The scene draws the API form, so what is seen
// is what the server gets.

const DEG = Math.PI / 180;
const round = (x, digits = 5) => Number(x.toFixed(digits));  // the shortest JSON of x at that precision

// Per kind: defaults of a new one (a centre is added) and the API form.
export const KINDS = {
  sphere: {
    defaults: { radius: 0.05 },
    api: (o) => ({ type: "sphere", center: o.center, radius: o.radius }),
  },
  box: {
    defaults: { half_extents: [0.045, 0.03, 0.02], yaw: 30, pitch: 0 },
    api: (o) => ({ type: "box", center: o.center, half_extents: [...o.half_extents],
                   rotation: yawPitchQuaternion(o.yaw, o.pitch) }),
  },
  capsule: {
    defaults: { length: 0.12, radius: 0.025, yaw: 0, pitch: 0 },
    api: (o) => {
      const d = yawPitchAxis(o.yaw, o.pitch).map((x) => (x * o.length) / 2);
      return { type: "capsule", a: o.center.map((c, k) => round(c - d[k])), b: o.center.map((c, k) => round(c + d[k])),
               radius: o.radius };
    },
  },
  points: {
    defaults: { cloud: "sphere", count: 400, extent: 0.04, radius: 0.006 },
    api: (o) => ({ type: "points", points: cloudPoints(o), radius: o.radius }),
  },
};

// The panel's size fields: which kinds have them and how they read and write an obstacle.
// Sizes the API bounds are kept within them here (positive, at most 100 m; clouds at most 20,000 points).
const size = (v) => Math.min(Math.max(v, 1e-4), 100);
const halfExtent = (k) => ({ get: (o) => o.half_extents[k], set: (o, v) => (o.half_extents[k] = size(v)) });
export const FIELDS = [
  { key: "radius", label: (o) => (o.type === "points" ? "point r" : "r"), kinds: ["sphere", "capsule", "points"],
    step: 0.005, get: (o) => o.radius, set: (o, v) => (o.radius = size(v)) },
  { key: "hx", label: () => "hx", kinds: ["box"], step: 0.005, ...halfExtent(0) },
  { key: "hy", label: () => "hy", kinds: ["box"], step: 0.005, ...halfExtent(1) },
  { key: "hz", label: () => "hz", kinds: ["box"], step: 0.005, ...halfExtent(2) },
  { key: "length", label: () => "length", kinds: ["capsule"], step: 0.01, get: (o) => o.length,
    set: (o, v) => (o.length = Math.min(Math.max(v, 0), 100)) },
  { key: "extent", label: () => "extent", kinds: ["points"], step: 0.005, get: (o) => o.extent,
    set: (o, v) => (o.extent = size(v)) },
  { key: "count", label: () => "points", kinds: ["points"], step: 50, get: (o) => o.count,
    set: (o, v) => (o.count = Math.min(Math.max(Math.round(v), 1), 20000)) },
  { key: "yaw", label: () => "yaw °", kinds: ["box", "capsule"], step: 5, get: (o) => o.yaw,
    set: (o, v) => (o.yaw = v) },
  { key: "pitch", label: () => "pitch °", kinds: ["box", "capsule"], step: 5, get: (o) => o.pitch,
    set: (o, v) => (o.pitch = v) },
  { key: "cloud", label: () => "on", kinds: ["points"], options: ["sphere", "patch"], get: (o) => o.cloud,
    set: (o, v) => (o.cloud = v) },
];

export function newObstacle(type, center) {
  return { type, center: [...center], ...structuredClone(KINDS[type].defaults) };
}

export const toApi = (o) => KINDS[o.type].api(o);

// A short description for the panel's list.
export function describe(o) {
  const c = `(${o.center.map((x) => x.toFixed(3)).join(", ")})`;
  const half = () => o.half_extents.map((x) => x.toFixed(3)).join(" × ");
  if (o.type === "box") return `box ${c} half ${half()}, yaw ${o.yaw}°, pitch ${o.pitch}°`;
  if (o.type === "capsule") return `capsule ${c} length ${o.length.toFixed(3)} r ${o.radius.toFixed(3)}`;
  if (o.type === "points")
    return `points ${c} ${o.count} on a ${o.cloud} of ${o.extent.toFixed(3)}, r ${o.radius.toFixed(3)}`;
  return `sphere ${c} r ${o.radius.toFixed(3)}`;
}

// Unit quaternion [w, x, y, z] of a yaw about z after a pitch that lifts the box's x axis (about -y).
export function yawPitchQuaternion(yawDeg, pitchDeg) {
  const y = (yawDeg * DEG) / 2, p = (pitchDeg * DEG) / 2;
  const cz = Math.cos(y), sz = Math.sin(y), cp = Math.cos(p), sp = Math.sin(p);
  return [cz * cp, sz * sp, -cz * sp, sz * cp].map((x) => round(x, 9));
}

// Where that rotation takes the x axis: the capsule's axis.
export function yawPitchAxis(yawDeg, pitchDeg) {
  const y = yawDeg * DEG, p = pitchDeg * DEG;
  return [Math.cos(p) * Math.cos(y), Math.cos(p) * Math.sin(y), Math.sin(p)];
}

// A sensor-like cloud around the centre: evenly spread on a sphere of radius `extent` (golden-angle
// spiral), or on a horizontal square patch of half side `extent` (a table top). Deterministic.
export function cloudPoints(o) {
  const n = o.count, pts = [];
  if (o.cloud === "patch") {
    const side = Math.max(1, Math.round(Math.sqrt(n)));
    for (let k = 0; k < n; k++) {
      const i = k % side, j = Math.floor(k / side), rows = Math.ceil(n / side);
      const u = side > 1 ? (2 * i) / (side - 1) - 1 : 0, v = rows > 1 ? (2 * j) / (rows - 1) - 1 : 0;
      pts.push([round(o.center[0] + o.extent * u), round(o.center[1] + o.extent * v), round(o.center[2])]);
    }
    return pts;
  }
  const golden = Math.PI * (3 - Math.sqrt(5));
  for (let k = 0; k < n; k++) {
    const z = 1 - (2 * k + 1) / n, r = Math.sqrt(Math.max(0, 1 - z * z));
    pts.push([round(o.center[0] + o.extent * r * Math.cos(golden * k)),
              round(o.center[1] + o.extent * r * Math.sin(golden * k)), round(o.center[2] + o.extent * z)]);
  }
  return pts;
}
