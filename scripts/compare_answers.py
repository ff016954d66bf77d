#!/usr/bin/env python3
"""Compare the answers of two roadmap-server binaries over one store, request by request.

  scripts/compare_answers.py REFERENCE CANDIDATE --data STORE [--no-verify] [--timeout-ms MS] [--keep-logs DIR]

Starts both servers on loopback over STORE, builds a corpus of requests from the store (ids spread over its
configurations, goals at their tips), sends each request to the reference and then to the candidate, one at
a time, and compares the HTTP status and the body with its timing fields left out (keys ending in _ms or
_us, uptime_s, elapsed, created_at). Prints one line per request, `equal` or `different` with the first differing
field, then the counts; exits 1 on any difference, 2 when a server does not start.
"""
import argparse
import json
import math
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "integration"))
import http_wire  # noqa: E402 (raw HTTP on loopback, shared with the tests)

TIMING_KEYS = {"uptime_s", "elapsed", "created_at"}  # created_at: a scene's upload time


def is_timing(key):
    return key.endswith("_ms") or key.endswith("_us") or key in TIMING_KEYS


def without_timing(value):
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if not is_timing(k)}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


def first_difference(a, b, path="$"):
    """The path and both values where a and b first differ, or None."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                return path + "." + k, a.get(k, "<absent>"), b.get(k, "<absent>")
            d = first_difference(a[k], b[k], path + "." + k)
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        for i, (x, y) in enumerate(zip(a, b)):
            d = first_difference(x, y, "%s[%d]" % (path, i))
            if d:
                return d
        if len(a) != len(b):
            return path + ".length", len(a), len(b)
        return None
    if type(a) is not type(b) or a != b:
        return path, a, b
    return None


class Server:
    def __init__(self, binary, store, extra, log_path):
        self.log_path = log_path
        self.log = open(log_path, "w")
        self.proc = subprocess.Popen([binary, "--data", store, "--port", "0"] + extra, stdout=self.log,
                                     stderr=self.log)
        self.port = None
        deadline = time.time() + 300
        while time.time() < deadline:
            if self.port is None:
                m = re.search(r"listening on 127\.0\.0\.1:(\d+)", open(log_path).read())
                if m:
                    self.port = int(m.group(1))
            if self.proc.poll() is not None:
                raise RuntimeError("%s exited: %s" % (binary, open(log_path).read()[-2000:]))
            if self.port is not None:
                try:
                    if request(self.port, "GET", "/v1/health")[0] == 200:
                        return
                except OSError:
                    pass
            time.sleep(0.1)
        self.stop()
        raise RuntimeError("%s not ready within 300 s" % binary)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()


def request(port, method, path, body=None, content_type="application/json"):
    """One HTTP/1.1 request on a fresh connection: (status, body bytes)."""
    status, _, data = http_wire.request(port, method, path, body, content_type, timeout=600)
    return status, data


def decoded(body):
    try:
        return json.loads(body)
    except ValueError:
        return {"<text>": body.decode("utf-8", "replace")}


def corpus(port, timeout_ms):
    """(name, method, path, body, content_type) for every request compared, built from the store."""
    _, info = request(port, "GET", "/v1/roadmap")
    n = json.loads(info)["configurations"]
    ids = [n // 7 + 3, n // 3 + 11, n // 2 + 5, (2 * n) // 3 + 1, (5 * n) // 6 + 7, 17]

    def fk(i):
        return json.loads(request(port, "POST", "/v1/fk", {"config": {"id": i}})[1])

    tips = {i: fk(i)["tip"] for i in ids}
    tangents = {i: fk(i)["tip_frame"]["tangent"] for i in ids}
    a, b, c, d, e, f = ids
    mid = [(x + y) / 2 for x, y in zip(tips[a], tips[b])]
    opts = {"timeout_ms": timeout_ms}
    traj = {"max_velocity": 0.01, "max_acceleration": 0.05, "dt": 0.05}

    def plan(start, goal, **kw):
        body = {"start": start, "goal": goal, "options": dict(opts, **kw.pop("options", {}))}
        body.update(kw)
        return body

    def cloud(center, radius, count):
        pts = []
        for k in range(count):
            z = 1 - (2 * k + 1) / count
            r, t = math.sqrt(max(0.0, 1 - z * z)), k * math.pi * (3 - math.sqrt(5))
            pts.append([round(center[0] + radius * r * math.cos(t), 6), round(center[1] + radius * r * math.sin(t), 6),
                        round(center[2] + radius * z, 6)])
        return pts

    sphere = {"type": "sphere", "center": mid, "radius": 0.02}
    box = {"type": "box", "center": [mid[0], mid[1], mid[2] + 0.03], "half_extents": [0.02, 0.015, 0.01]}
    capsule = {"type": "capsule", "a": [mid[0] - 0.03, mid[1], mid[2]], "b": [mid[0] + 0.03, mid[1], mid[2]],
               "radius": 0.01}
    points = {"type": "points", "points": cloud(mid, 0.025, 200), "radius": 0.002}
    kinds = {"sphere": [sphere], "box": [box], "capsule": [capsule], "points": [points],
             "all": [sphere, box, capsule, points]}

    out = [("health", "GET", "/v1/health", None), ("roadmap", "GET", "/v1/roadmap", None),
           ("robots", "GET", "/v1/robots", None), ("robot roadmap", "GET", "/v1/robots/default/roadmap", None),
           ("fk id", "POST", "/v1/fk", {"config": {"id": c}}),
           ("fk lengths", "POST", "/v1/fk", {"config": {"lengths": [[0.01, -0.005], [0.0, 0.002], [-0.02, 0.01]]}}),
           ("reach", "POST", "/v1/reach", {"point": tips[d]}),
           ("reach bins", "POST", "/v1/reach", {"point": tips[e], "bins": 16})]
    for refine in ("auto", "none", "cubes", "free"):
        out += [("plan id->id %s" % refine, "POST", "/v1/plan", plan({"id": a}, {"id": b}, options={"refine": refine})),
                ("plan id->point %s" % refine, "POST", "/v1/plan",
                 plan({"id": c}, {"point": tips[d]}, options={"refine": refine})),
                ("plan point->point %s" % refine, "POST", "/v1/plan",
                 plan({"point": tips[e]}, {"point": tips[a]}, options={"refine": refine})),
                ("plan direction %s" % refine, "POST", "/v1/plan",
                 plan({"id": f}, {"id": d, "direction": tangents[d], "tolerance_deg": 20}, options={"refine": refine})),
                ("plan actuator metric %s" % refine, "POST", "/v1/plan",
                 plan({"id": b}, {"id": e}, options={"refine": refine, "metric": "actuator"}))]
        for kind, obstacles in kinds.items():
            out.append(("plan %s %s" % (kind, refine), "POST", "/v1/plan",
                        plan({"id": a}, {"id": b}, obstacles=obstacles, options={"refine": refine, "arm_radius": 0.002})))
        # Obstacles across the direct motions: the portfolio's later stages answer.
        for start, goal, frac, radius, clouds in ((a, b, 0.5, 0.05, False), (c, d, 0.5, 0.04, True),
                                                  (c, d, 0.3, 0.02, True)):
            centre = [x + (y - x) * frac for x, y in zip(tips[start], tips[goal])]
            walls = [("sphere", {"type": "sphere", "center": centre, "radius": radius})]
            if clouds:  # (a 5 cm shell on the full store takes the exact planner past a minute)
                walls.append(("cloud", {"type": "points", "points": cloud(centre, radius, 300), "radius": 0.003}))
            for kind, wall in walls:
                out.append(("plan wall %s %d-%d %s %s" % (kind, start, goal, frac, refine), "POST", "/v1/plan",
                            plan({"id": start}, {"id": goal}, obstacles=[wall], options={"refine": refine})))
        out.append(("plan trajectory %s" % refine, "POST", "/v1/plan",
                    plan({"id": c}, {"point": tips[e]}, obstacles=[sphere], options={"refine": refine, "trajectory": traj})))
    out += [("plan same cube", "POST", "/v1/plan", plan({"id": a}, {"point": tips[a]})),
            ("plan max_step", "POST", "/v1/plan", plan({"id": a}, {"id": b}, options={"max_step": 3})),
            ("plan max_step none", "POST", "/v1/plan", plan({"id": c}, {"id": d}, options={"max_step": 2, "refine": "none"})),
            ("plan max_step trajectory", "POST", "/v1/plan",
             plan({"id": c}, {"id": d}, options={"max_step": 3, "trajectory": traj})),
            ("plan trajectory off", "POST", "/v1/plan", plan({"id": c}, {"point": tips[e]}, obstacles=[sphere])),
            ("plan trajectory blended", "POST", "/v1/plan",
             plan({"id": d}, {"id": f}, options={"trajectory": dict(traj, path_tolerance=0.001, dt=0.02)})),
            ("plan backbone", "POST", "/v1/plan", plan({"id": b}, {"id": c}, options={"include_backbone": True})),
            ("plan outside", "POST", "/v1/plan", plan({"id": a}, {"point": [2.0, 0, 0]})),
            ("plan lengths start", "POST", "/v1/plan",
             plan({"lengths": [[0.01, -0.005], [0.0, 0.002], [-0.02, 0.01]]}, {"id": d})),
            ("ik id", "POST", "/v1/ik", plan({"id": a}, {"point": tips[b]})),
            ("ik direction", "POST", "/v1/ik", plan({"id": f}, {"id": d, "direction": tangents[d], "tolerance_deg": 20})),
            ("ik obstacles", "POST", "/v1/ik", plan({"id": c}, {"point": tips[d]}, obstacles=kinds["all"])),
            ("ik trajectory", "POST", "/v1/ik", plan({"id": c}, {"point": tips[e]}, options={"trajectory": traj})),
            ("batch", "POST", "/v1/plan/batch",
             {"options": opts, "queries": [plan({"id": a}, {"id": b}), plan({"id": c}, {"point": tips[d]}, obstacles=[box]),
                                           plan({"id": e}, {"id": f}, options={"refine": "cubes", "trajectory": traj}),
                                           {"start": {"id": n + 5}, "goal": {"id": a}}]}),
            # One trajectory over the batch's points (--max-batch-points below): refused whatever the order.
            ("batch trajectory budget", "POST", "/v1/plan/batch",
             {"options": opts, "queries": [plan({"id": d}, {"id": f}),
                                           plan({"id": c}, {"point": tips[e]}, options={"trajectory": dict(traj, dt=0.0007)}),
                                           plan({"id": a}, {"id": b})]}),
            ("scene put", "PUT", "/v1/scenes/cell", {"obstacles": [sphere, box, capsule]}),
            ("scene put cloud", "PUT", "/v1/scenes/cloud", {"obstacles": [points]}),
            ("scene get", "GET", "/v1/scenes/cell", None),
            ("scene list", "GET", "/v1/scenes", None),
            ("plan scene", "POST", "/v1/plan", plan({"id": a}, {"id": b}, scene="cell")),
            ("plan scene refine", "POST", "/v1/plan",
             plan({"id": c}, {"point": tips[d]}, scene="cloud", obstacles=[sphere], options={"refine": "free"})),
            ("ik scene", "POST", "/v1/ik", plan({"id": a}, {"point": tips[b]}, scene="cell")),
            ("batch scene", "POST", "/v1/plan/batch", {"queries": [plan({"id": a}, {"id": b}, scene="cloud")]}),
            ("scene delete", "DELETE", "/v1/scenes/cloud", None)]
    bad = [("bad malformed json", "POST", "/v1/plan", b'{"start": {"id": 1}, "goal":'),
           ("bad unknown field", "POST", "/v1/plan", {"start": {"id": a}, "goal": {"id": b}, "colour": 1}),
           ("bad missing goal", "POST", "/v1/plan", {"start": {"id": a}}),
           ("bad id range", "POST", "/v1/plan", plan({"id": n + 10}, {"id": b})),
           ("bad goal type", "POST", "/v1/plan", plan({"id": a}, {"point": ["0.1", 0, 0]})),
           ("bad refine", "POST", "/v1/plan", plan({"id": a}, {"id": b}, options={"refine": "best"})),
           ("bad metric", "POST", "/v1/plan", plan({"id": a}, {"id": b}, options={"metric": "miles"})),
           ("bad timeout", "POST", "/v1/plan", plan({"id": a}, {"id": b}, options={"timeout_ms": -4})),
           ("bad obstacle type", "POST", "/v1/plan", plan({"id": a}, {"id": b}, obstacles=[{"type": "cone"}])),
           ("bad sphere radius", "POST", "/v1/plan",
            plan({"id": a}, {"id": b}, obstacles=[{"type": "sphere", "center": mid, "radius": -1}])),
           ("bad trajectory velocity", "POST", "/v1/plan",
            plan({"id": a}, {"id": b}, options={"trajectory": {"max_velocity": 0, "max_acceleration": 1}})),
           ("bad trajectory too many points", "POST", "/v1/plan",
            plan({"id": c}, {"point": tips[e]}, options={"trajectory": dict(traj, dt=1e-5)})),
           ("bad ik start point", "POST", "/v1/ik", plan({"point": tips[a]}, {"id": b})),
           ("bad ik refine", "POST", "/v1/ik", plan({"id": a}, {"id": b}, options={"refine": "free"})),
           ("bad scene not found", "POST", "/v1/plan", plan({"id": a}, {"id": b}, scene="nowhere")),
           ("bad scene name", "PUT", "/v1/scenes/Bad%20Name", {"obstacles": []}),
           ("bad batch empty", "POST", "/v1/plan/batch", {"queries": []}),
           ("bad batch field", "POST", "/v1/plan/batch", {"queries": [plan({"id": a}, {"id": b})], "extra": 1}),
           ("bad content type", "POST", "/v1/plan", plan({"id": a}, {"id": b})),
           ("bad fk", "POST", "/v1/fk", {"config": {"point": tips[a]}}),
           ("bad reach bins", "POST", "/v1/reach", {"point": tips[a], "bins": 0}),
           ("bad route", "GET", "/v1/nothing", None)]
    out += bad
    return [(name, method, path, body, "text/plain" if name == "bad content type" else "application/json")
            for name, method, path, body in out]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("reference", help="the reference roadmap-server binary")
    ap.add_argument("candidate", help="the roadmap-server binary compared with it")
    ap.add_argument("--data", required=True, help="the store both servers serve")
    ap.add_argument("--no-verify", action="store_true", help="start the servers with --no-verify")
    ap.add_argument("--timeout-ms", type=float, default=60000, help="every plan's options.timeout_ms")
    ap.add_argument("--keep-logs", help="write the servers' logs into this directory")
    ap.add_argument("--only", help="compare only the requests whose name contains this")
    args = ap.parse_args()
    extra = ["--timeout-ms", str(int(args.timeout_ms)), "--max-timeout-ms", str(int(args.timeout_ms)),
             "--max-batch-ms", str(int(4 * args.timeout_ms)), "--max-batch-points", "5000"]
    if args.no_verify:
        extra.append("--no-verify")
    logs = args.keep_logs or tempfile.mkdtemp(prefix="compare-answers-")
    os.makedirs(logs, exist_ok=True)
    servers = []
    try:
        for name, binary in (("reference", args.reference), ("candidate", args.candidate)):
            servers.append(Server(binary, args.data, extra, os.path.join(logs, name + ".log")))
    except RuntimeError as e:
        print(e, file=sys.stderr)
        for s in servers:
            s.stop()
        return 2
    ref, cand = servers
    equal = different = 0
    try:
        for name, method, path, body, ctype in corpus(ref.port, args.timeout_ms):
            if args.only and args.only not in name:
                continue
            answers = [request(s.port, method, path, body, ctype) for s in (ref, cand)]
            (sa, ba), (sb, bb) = [(st, without_timing(decoded(b))) for st, b in answers]
            diff = ("$status", sa, sb) if sa != sb else first_difference(ba, bb)
            # An answer the deadline cut short depends on the machine's speed: said, and compared all the same.
            cut = " (deadline_hit)" if any(isinstance(x, dict) and x.get("stats", {}).get("deadline_hit")
                                           for x in (ba, bb)) else ""
            if diff is None:
                equal += 1
                print("equal      %-36s %d%s" % (name, sa, cut))
            else:
                different += 1
                where, x, y = diff
                print("different  %-36s %s: reference %s, candidate %s%s" %
                      (name, where, json.dumps(x)[:200], json.dumps(y)[:200], cut))
    finally:
        for s in servers:
            s.stop()
    print("%d equal, %d different" % (equal, different))
    return 1 if different else 0


if __name__ == "__main__":
    sys.exit(main())
