// The public HTTP API (docs/http.md), nothing else.

export class ApiError extends Error {
  constructor(status, code, message) {
    super(`${code}: ${message} (HTTP ${status})`);
    this.status = status;
    this.code = code;
  }
}

// A server with access control (docs/http.md) wants Authorization: Bearer TOKEN on every API call. The
// token is kept in sessionStorage: this tab only, gone when it closes.
const TOKEN_KEY = "roadmap-token";
let token = "";
try { token = sessionStorage.getItem(TOKEN_KEY) || ""; } catch (e) { /* storage disabled: the field only */ }
export const currentToken = () => token;
export function useToken(value) {
  token = (value || "").trim();
  sceneUpload = null;  // another token may be another client, who has its own scenes
  try {
    if (token) sessionStorage.setItem(TOKEN_KEY, token);
    else sessionStorage.removeItem(TOKEN_KEY);
  } catch (e) { /* storage disabled */ }
}

async function call(method, path, body) {
  const init = { method, headers: {} };
  if (token) init.headers["Authorization"] = "Bearer " + token;
  if (body !== undefined) {
    init.headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  const res = await fetch(path, init);
  const data = await res.json().catch(() => null);
  if (!res.ok) {
    const e = (data && data.error) || { code: "http_" + res.status, message: res.statusText };
    throw new ApiError(res.status, e.code, e.message);
  }
  return data;
}

// The robot every call below asks for (docs/spec.md 12.3): its routes /v1/robots/NAME/...; null: the
// unprefixed routes, the store's default robot (and all an older server has).
let robotPrefix = "/v1";
export function useRobot(name) {
  robotPrefix = name ? `/v1/robots/${encodeURIComponent(name)}` : "/v1";
}
export const prefix = () => robotPrefix;

// The store's robots, or null from a server without GET /v1/robots.
export const robots = () => call("GET", "/v1/robots").catch((e) => {
  if (e.status === 404) return null;
  throw e;
});
export const roadmapInfo = () => call("GET", robotPrefix + "/roadmap");
// At most `max` of an uploaded scene's cloud points, evenly chosen (docs/http.md "Scenes from sensors").
export const scenePoints = (name, max) =>
  call("GET", `${robotPrefix}/scenes/${encodeURIComponent(name)}?points=${max}`);
export const fk = (config) => call("POST", robotPrefix + "/fk", { config });

// Options a server may not know yet (older servers lack them); a server that refuses one as unknown gets
// the request again without it, and the caller learns which were dropped.
const OPTIONAL_OPTIONS = ["refine", "trajectory"];

// A trajectory of more points than the server allows is asked again, sampled this much more coarsely.
const COARSER_DT = 5;

// The page's obstacles go up once as its own scene (docs/spec.md 12.2) and its queries name it: a cloud is
// sent and prepared once, not with every plan. A server without scenes gets them inline.
const PAGE_SCENE = "viewer-" + Math.random().toString(36).slice(2, 10);
let sceneUpload = null;  // {key, promise} of the obstacles last uploaded, for this robot
let scenesMissing = false;

function uploadScene(obstacles) {
  const key = robotPrefix + " " + JSON.stringify(obstacles);
  if (!sceneUpload || sceneUpload.key !== key) {
    const promise = call("PUT", `${robotPrefix}/scenes/${PAGE_SCENE}`, { obstacles });
    sceneUpload = { key, promise };
    promise.catch(() => { if (sceneUpload && sceneUpload.promise === promise) sceneUpload = null; });
  }
  return sceneUpload.promise;
}

async function withScene(req) {
  if (scenesMissing || !req.obstacles || !req.obstacles.length) return req;
  try {
    await uploadScene(req.obstacles);
  } catch (e) {
    if (e.status === 404 || e.status === 405) scenesMissing = true;  // a server that predates scenes
    if (scenesMissing) return req;
    throw e;
  }
  const named = { ...req, scene: PAGE_SCENE };
  delete named.obstacles;
  return named;
}

export async function query(endpoint, request) {
  const inline = structuredClone(request);
  let req = await withScene(inline);
  const dropped = [];
  for (let attempt = 0; attempt < 6; attempt++) {
    try {
      return { answer: await call("POST", `${robotPrefix}/${endpoint}`, req), dropped, refused: attempt };
    } catch (e) {
      if (e.code === "scene_not_found") {  // dropped by the server's budget, or the server restarted
        sceneUpload = null;
        req = await withScene(inline);
        continue;
      }
      const traj = req.options && req.options.trajectory;
      if (e.code === "too_many_points" && traj) {
        traj.dt *= COARSER_DT;
        continue;
      }
      const name = OPTIONAL_OPTIONS.find((o) => req.options && o in req.options &&
        e.code === "unknown_field" && e.message.includes("options." + o));
      if (!name) throw e;
      delete req.options[name];
      dropped.push(name);
    }
  }
  throw new ApiError(0, "gave_up", "the server refused every variant of the request");
}
