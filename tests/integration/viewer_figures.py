"""A viewer figure of one robot of a store: a roadmap-server with the viewer on the store, a query (a start, a
goal and a sphere that have a path, picked through the API), posed and planned through the page's own controls
in Debian's chromium (headless, SwiftShader WebGL; viewer_figures.mjs), and a screenshot in mid-motion.

    python3 tests/integration/viewer_figures.py --data STORE --robot arm-four-section \
        --screenshot docs/figures/viewer_four_section.png
"""
import argparse
import math
import os
import random
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
os.environ.setdefault("ROADMAP_BIN", os.path.join(SOURCE, "build"))
os.environ.setdefault("ROADMAP_SCRATCH", os.path.join(SOURCE, "build", "tests", "scratch"))
os.environ.setdefault("ROADMAP_SCHEMAS", os.path.join(SOURCE, "schema", "http"))
import harness as h  # noqa: E402

ARM_RADIUS = 0.0125  # the page's defaults, sent with every query
PAGE_OPTIONS = {"arm_radius": ARM_RADIUS, "refine": "auto",
                "trajectory": {"max_velocity": 0.02, "max_acceleration": 0.05, "dt": 0.02}}


def post(port, robot, endpoint, body):
    status, _, ans = h.request_json(port, "POST", "/v1/robots/%s/%s" % (robot, endpoint), body, timeout=120)
    if status != 200:
        raise RuntimeError("%s: %d %s" % (endpoint, status, ans))
    return ans


def pick_query(port, robot, seed):
    """A start id, goal point and sphere (centre and radius, rounded as the page's inputs keep them) whose
    plan is ok: start and goal tips far apart and above the base, the sphere on the line between them."""
    status, _, info = h.request_json(port, "GET", "/v1/robots/%s/roadmap" % robot)
    sections = info["robot"].get("sections") or [info["robot"]] * 3
    reach = sum(s["L"] + s["sigma"] for s in sections)
    rng = random.Random(seed)
    for _ in range(200):
        start, other = rng.randrange(info["configurations"]), rng.randrange(info["configurations"])
        a = post(port, robot, "fk", {"config": {"id": start}})["tip"]
        goal = [round(x, 3) for x in post(port, robot, "fk", {"config": {"id": other}})["tip"]]
        if math.dist(a, goal) < 0.6 * reach or min(a[2], goal[2]) < 0.25 * reach:
            continue
        sphere = [round((x + y) / 2, 3) for x, y in zip(a, goal)] + [round(0.12 * reach, 3)]
        req = {"start": {"id": start}, "goal": {"point": goal},
               "obstacles": [{"type": "sphere", "center": sphere[:3], "radius": sphere[3]}], "options": PAGE_OPTIONS}
        ans = post(port, robot, "plan", req)
        if ans["status"] == "ok":
            return start, goal, sphere
    raise RuntimeError("no solvable query found for " + robot)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True, help="the store to serve")
    ap.add_argument("--robot", required=True)
    ap.add_argument("--screenshot", required=True)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--at-fraction", default="0.55", help="where in the motion the arm is shown")
    args = ap.parse_args()
    browser = os.path.join(SOURCE, "tests", "browser")
    if not os.path.isdir(os.path.join(browser, "node_modules", "playwright-core")):
        sys.exit("npm packages missing: run scripts/install-deps.sh (npm ci in web/ and tests/browser/)")
    server = h.Server(args.data, "--web", os.path.join(SOURCE, "web"), "--no-verify",
                      log_dir=h.fresh_dir("viewer-figures-log"))
    try:
        start, goal, sphere = pick_query(server.port, args.robot, args.seed)
        print("robot %s: start %d, goal %s, sphere %s" % (args.robot, start, goal, sphere), flush=True)
        values = {"url": "http://127.0.0.1:%d/" % server.port, "robot": args.robot, "start-id": start,
                  "goal": ",".join(map(str, goal)), "sphere": ",".join(map(str, sphere)),
                  "at-fraction": args.at_fraction, "screenshot": os.path.abspath(args.screenshot),
                  "modules": browser}
        cmd = ["node", os.path.join(HERE, "viewer_figures.mjs")] + ["--%s=%s" % kv for kv in values.items()]
        code = subprocess.run(cmd).returncode
    finally:
        server.stop()
    sys.exit(code)


if __name__ == "__main__":
    main()
