// The public HTTP API (docs/http.md), nothing else.

export class ApiError extends Error {
  constructor(status, code, message) {
    super(`${code}: ${message} (HTTP ${status})`);
    this.status = status;
    this.code = code;
  }
}

async function call(method, path, body) {
  const init = { method, headers: {} };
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
export const fk = (config) => call("POST", robotPrefix + "/fk", { config });

// Options a server may not know yet (older servers lack them); a server that refuses one as unknown gets
// the request again without it, and the caller learns which were dropped.
const OPTIONAL_OPTIONS = ["refine", "trajectory"];

// A trajectory of more points than the server allows is asked again, sampled this much more coarsely.
const COARSER_DT = 5;

export async function query(endpoint, request) {
  const req = structuredClone(request);
  const dropped = [];
  for (let attempt = 0; attempt < 6; attempt++) {
    try {
      return { answer: await call("POST", `${robotPrefix}/${endpoint}`, req), dropped, refused: attempt };
    } catch (e) {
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
