"""The viewer in a real browser: a roadmap-server on loopback, Debian's chromium driven by viewer_test.mjs.

Without --data it builds a small roadmap and picks, with roadmap-query, a start, goal, sphere, box and
capsule that have a path (so the test knows the page must show one). With --data it serves that store (for
the README figure: --data data --screenshot docs/figures/viewer.png) and poses the README's
example query with a box, a capsule and a point cloud beside its sphere. Its small store holds a second robot
(shorter sections, a joint offset, docs/spec.md 12.3) that the page is then switched to; --switch-robot NAME
does the same on a store given with --data.
"""
import argparse
import json
import math
import os
import random
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
# ctest sets these; by hand, the default build directory is used.
os.environ.setdefault("ROADMAP_BIN", os.path.join(SOURCE, "build"))
os.environ.setdefault("ROADMAP_SCRATCH", os.path.join(SOURCE, "build", "tests", "scratch"))
os.environ.setdefault("ROADMAP_SCHEMAS", os.path.join(SOURCE, "schema", "http"))
sys.path.insert(0, os.path.join(SOURCE, "tests", "integration"))
import harness as h  # noqa: E402

ARM_RADIUS = 0.0125  # the page's default arm radius, sent with every query
# The README figure's box (x, y, z, hx, hy, hz, yaw, pitch), capsule (x, y, z, length, r, yaw, pitch) and
# cloud (x, y, z, extent, count, point radius) beside its sphere, near the path of its query.
FIGURE_BOX = [0.13, 0.12, 0.14, 0.04, 0.025, 0.015, 35, 20]
FIGURE_CAPSULE = [-0.16, 0.04, 0.2, 0.1, 0.015, 70, 15]
FIGURE_CLOUD = [0.17, 0.26, 0.24, 0.03, 600, 0.004]
# The small store's second robot: 11 cm sections with 2 cm joints between them, rotated 0.5 rad.
SECOND_ROBOT = {"name": "short", "L": 0.11, "sigma": 0.02, "gamma": 0.5,
                "discretization": {"samples_per_actuator": 12, "cube_size": 0.02}}


# The page's API form of its box, capsule and cloud (web/obstacles.js), for roadmap-query to check.
def yaw_pitch_quaternion(yaw, pitch):
    y, p = math.radians(yaw) / 2, math.radians(pitch) / 2
    return [round(v, 9) for v in (math.cos(y) * math.cos(p), math.sin(y) * math.sin(p), -math.cos(y) * math.sin(p),
                                  math.sin(y) * math.cos(p))]


def page_obstacles(sphere, box, capsule, cloud):
    x, y, z, r = sphere
    out = [{"type": "sphere", "center": [x, y, z], "radius": r}]
    x, y, z, hx, hy, hz, yaw, pitch = box
    out.append({"type": "box", "center": [x, y, z], "half_extents": [hx, hy, hz],
                "rotation": yaw_pitch_quaternion(yaw, pitch)})
    x, y, z, length, r, yaw, pitch = capsule
    yaw, pitch = math.radians(yaw), math.radians(pitch)
    d = [math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), math.sin(pitch)]
    out.append({"type": "capsule", "a": [round(c - length / 2 * v, 5) for c, v in zip((x, y, z), d)],
                "b": [round(c + length / 2 * v, 5) for c, v in zip((x, y, z), d)], "radius": r})
    x, y, z, extent, count, r = cloud
    golden, pts = math.pi * (3 - math.sqrt(5)), []
    for k in range(int(count)):
        w = 1 - (2 * k + 1) / count
        s = math.sqrt(max(0.0, 1 - w * w))
        pts.append([round(x + extent * s * math.cos(golden * k), 5), round(y + extent * s * math.sin(golden * k), 5),
                    round(z + extent * w, 5)])
    out.append({"type": "points", "points": pts, "radius": r})
    return out


def solvable_query(store, n):
    """A start id, goal point, sphere, box, capsule and point cloud (rounded as the page's inputs round them)
    with a roadmap path; the obstacles sit along the line from the start tip to the goal, off to its sides."""
    rng = random.Random(11)
    for _ in range(80):
        start, goal_id = rng.randrange(n), rng.randrange(n)
        _, a = h.query_cli(store, "fk", {"config": {"id": start}})
        _, b = h.query_cli(store, "fk", {"config": {"id": goal_id}})
        goal = [round(x, 3) for x in b["tip"]]

        def at(u, dz=0.0):
            return [round(x + u * (y - x) + (dz if k == 2 else 0.0), 3) for k, (x, y) in enumerate(zip(a["tip"], goal))]
        sphere = at(0.5) + [0.03]
        box = at(0.25, 0.03) + [0.03, 0.02, 0.015, 35, 20]
        capsule = at(0.75, -0.03) + [0.08, 0.015, 60, 10]
        cloud = at(0.5, 0.06) + [0.025, 300, 0.005]
        obstacles = page_obstacles(sphere, box, capsule, cloud)
        req = {"start": {"id": start}, "goal": {"point": goal}, "obstacles": obstacles,
               "options": {"arm_radius": ARM_RADIUS, "refine": "cubes"}}  # the mode the page test selects
        code, answer = h.query_cli(store, "plan", req)
        far = sum((x - y) ** 2 for x, y in zip(a["tip"], goal)) ** 0.5 > 0.25
        if code == 0 and answer.get("status") == "ok" and far and len(answer["waypoints"]) >= 4:
            return start, goal, sphere, box, capsule, cloud
    raise RuntimeError("no solvable query found on the test roadmap")


def as_arg(values):
    return ",".join("%.6g" % v for v in values)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", help="serve this store instead of a small test roadmap")
    ap.add_argument("--screenshot", help="where to write the PNG (default: the test scratch directory)")
    ap.add_argument("--refine", default="cubes")
    ap.add_argument("--switch-robot", help="with --data: the robot to switch the page to after the query")
    ap.add_argument("--auth", action="store_true",
                    help="serve with a token file (access control): the page is refused until its token is entered")
    args = ap.parse_args()
    modules = os.path.join(HERE, "node_modules", "playwright-core")
    if not os.path.isdir(modules) or not os.path.isdir(os.path.join(SOURCE, "web", "node_modules", "three")):
        sys.exit("npm packages missing: run scripts/install-deps.sh (npm ci in web/ and tests/browser/)")
    if args.data:
        store, extra, second = args.data, ["--no-verify"], args.switch_robot
        start, goal, sphere = 123456789, [0.1, 0.2, 0.3], [0.0, 0.1, 0.25, 0.05]
        box, capsule, cloud = FIGURE_BOX, FIGURE_CAPSULE, FIGURE_CLOUD
    else:
        store, extra, second = h.fresh_dir("viewer"), [], SECOND_ROBOT["name"]
        summary = h.build_roadmap(store, samples=12, cube=0.02)
        description = os.path.join(h.fresh_dir("viewer-robots"), "second.json")
        with open(description, "w") as f:
            json.dump(SECOND_ROBOT, f)
        subprocess.run([h.BUILD, "--out", store, "--robot", description], check=True, capture_output=True)
        start, goal, sphere, box, capsule, cloud = solvable_query(store, summary["configurations"])
    shot = os.path.abspath(args.screenshot or os.path.join(h.SCRATCH, "viewer-%d.png" % os.getpid()))
    robot_shot = os.path.join(os.path.dirname(shot), "viewer-robot-%d.png" % os.getpid())
    token = None
    if args.auth:
        token = "viewer-token-%d-0123456789abcdef" % os.getpid()
        tokens = os.path.join(h.fresh_dir("viewer-tokens"), "tokens.txt")
        with open(tokens, "w") as f:
            f.write("%s viewer read,write\n" % token)
        extra = extra + ["--auth-tokens", tokens]
    server = h.Server(store, "--web", os.path.join(SOURCE, "web"), *extra, log_dir=h.fresh_dir("viewer-log"))
    try:
        values = {"url": "http://127.0.0.1:%d/" % server.port, "start-id": start, "goal": as_arg(goal),
                  "sphere": as_arg(sphere), "box": as_arg(box), "capsule": as_arg(capsule),
                  "cloud": as_arg(cloud), "refine": args.refine, "screenshot": shot,
                  "switch-robot": second, "robot-screenshot": robot_shot if second else None, "token": token}
        # --name=value: a value may start with a minus sign
        cmd = ["node", os.path.join(HERE, "viewer_test.mjs")] + ["--%s=%s" % (k, v) for k, v in values.items() if v]
        print(" ".join(cmd), flush=True)
        code = subprocess.run(cmd, cwd=HERE).returncode
    finally:
        server.stop()
    if token and token in server.log_text():
        print("FAIL the token appears in the server's log")
        code = 1
    print("screenshot:", shot)
    if second:
        print("screenshot after switching robot:", robot_shot)
    sys.exit(code)


if __name__ == "__main__":
    main()
