"""The viewer in a real browser: a roadmap-server on loopback, Debian's chromium driven by viewer_test.mjs.

Without --data it builds a small roadmap and picks, with roadmap-query, a start, goal and sphere that have
a path (so the test knows the page must show one). With --data it serves that store (for the README figure:
--data /work/store-full --screenshot docs/figures/viewer.png) and poses the README's example query.
"""
import argparse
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


def solvable_query(store, n):
    """A start id, goal point and sphere (rounded as the page's inputs round them) with a roadmap path."""
    rng = random.Random(11)
    for _ in range(50):
        start, goal_id = rng.randrange(n), rng.randrange(n)
        _, a = h.query_cli(store, "fk", {"config": {"id": start}})
        _, b = h.query_cli(store, "fk", {"config": {"id": goal_id}})
        goal = [round(x, 3) for x in b["tip"]]
        center = [round((x + y) / 2, 3) for x, y in zip(a["tip"], goal)]
        sphere = center + [0.03]
        req = {"start": {"id": start}, "goal": {"point": goal},
               "obstacles": [{"type": "sphere", "center": center, "radius": 0.03}],
               "options": {"arm_radius": ARM_RADIUS}}
        code, answer = h.query_cli(store, "plan", req)
        far = sum((x - y) ** 2 for x, y in zip(a["tip"], goal)) ** 0.5 > 0.25
        if code == 0 and answer.get("status") == "ok" and far and len(answer["waypoints"]) >= 4:
            return start, goal, sphere
    raise RuntimeError("no solvable query found on the test roadmap")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", help="serve this store instead of a small test roadmap")
    ap.add_argument("--screenshot", help="where to write the PNG (default: the test scratch directory)")
    ap.add_argument("--refine", default="cubes")
    args = ap.parse_args()
    modules = os.path.join(HERE, "node_modules", "playwright-core")
    if not os.path.isdir(modules) or not os.path.isdir(os.path.join(SOURCE, "web", "node_modules", "three")):
        sys.exit("npm packages missing: run scripts/install-deps.sh (npm ci in web/ and tests/browser/)")
    if args.data:
        store, extra = args.data, ["--no-verify"]
        start, goal, sphere = 123456789, [0.1, 0.2, 0.3], [0.0, 0.1, 0.25, 0.05]
    else:
        store, extra = h.fresh_dir("viewer"), []
        summary = h.build_roadmap(store, samples=12, cube=0.02)
        start, goal, sphere = solvable_query(store, summary["configurations"])
    shot = os.path.abspath(args.screenshot or os.path.join(h.SCRATCH, "viewer-%d.png" % os.getpid()))
    server = h.Server(store, "--web", os.path.join(SOURCE, "web"), *extra, log_dir=h.fresh_dir("viewer-log"))
    try:
        cmd = ["node", os.path.join(HERE, "viewer_test.mjs"), "--url", "http://127.0.0.1:%d/" % server.port,
               "--start-id", str(start), "--goal", ",".join(map(str, goal)),
               "--sphere", ",".join(map(str, sphere)), "--refine", args.refine, "--screenshot", shot]
        print(" ".join(cmd), flush=True)
        code = subprocess.run(cmd, cwd=HERE).returncode
    finally:
        server.stop()
    print("screenshot:", shot)
    sys.exit(code)


if __name__ == "__main__":
    main()
