#!/usr/bin/env python3
"""Plans on one uploaded scene over HTTP (a benchmark, not a test; docs/obstacles.md).

Starts roadmap-server on DATA on a free loopback port, uploads SCENE (a PUT /v1/scenes body) once, then sends
the cases of a `roadmap-bench --scene` report (the same starts and goals) one after another, each in the
default mode and in "none", each on its own connection, and prints the wall times the client saw. With
--replace-depth N it first replaces another scene N times from a 640x480 uint16 depth frame sent raw (a table
0.9 m below the camera, three boxes on it, every pixel a point) and reports the server's `prepare_ms`.

  python3 scripts/scene_http_bench.py --data data --scene frame.json --cases docs/figures/scene_kinect_frame.json
"""
import argparse
import array
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "integration"))
from http_wire import request  # noqa: E402 (raw HTTP on loopback, shared with the tests)


def percentile(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


def summary(name, times_ms, statuses):
    counts = {s: statuses.count(s) for s in sorted(set(statuses))}
    print("%-8s n %3d  median %8.1f ms  p95 %8.1f  p99 %8.1f  max %8.1f  statuses %s" % (
        name, len(times_ms), percentile(times_ms, 0.5), percentile(times_ms, 0.95), percentile(times_ms, 0.99),
        max(times_ms), counts))
    return {"median_ms": percentile(times_ms, 0.5), "p95_ms": percentile(times_ms, 0.95),
            "p99_ms": percentile(times_ms, 0.99), "max_ms": max(times_ms), "statuses": counts}


def depth_frame(width=640, height=480):
    """A table 0.9 m below a downward camera with three boxes on it, in millimetres (uint16, little-endian)."""
    boxes = [(120, 200, 90, 180, 780), (300, 420, 260, 400, 820), (470, 590, 80, 200, 700)]
    depth = array.array("H", [900]) * (width * height)
    for x0, x1, y0, y1, d in boxes:
        for y in range(y0, y1):
            depth[y * width + x0:y * width + x1] = array.array("H", [d]) * (x1 - x0)
    if sys.byteorder != "little":
        depth.byteswap()
    source = {"depth_image": {"width": width, "height": height, "encoding": "uint16", "depth_scale": 0.001,
                              "fx": 525.0, "fy": 525.0, "cx": 319.5, "cy": 239.5,
                              "pose": {"position": [0.0, 0.0, 0.9], "orientation": [0.0, 1.0, 0.0, 0.0]}},
              "radius": 0.005}
    return depth.tobytes(), {"Scene-Source": json.dumps(source, separators=(",", ":"))}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--scene", required=True, help="a PUT /v1/scenes body (JSON)")
    ap.add_argument("--cases", required=True, help="a roadmap-bench --scene report whose cases to send")
    ap.add_argument("--server", default=os.path.join(ROOT, "build", "server", "roadmap-server"))
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--replace-depth", type=int, default=0, help="raw depth-frame replacements to time first")
    ap.add_argument("--json", help="write the figures here")
    args = ap.parse_args()

    with open(args.scene, "rb") as f:
        body = f.read()
    with open(args.cases) as f:
        cases = json.load(f)["scene"]["per_case"]
    tmp = tempfile.mkdtemp()
    port_file = os.path.join(tmp, "port")
    server = subprocess.Popen([args.server, "--data", args.data, "--port", "0", "--port-file", port_file,
                               "--threads", str(args.threads), "--max-scene-body", str(max(len(body) + 1, 16 << 20))],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        for _ in range(600):
            if os.path.exists(port_file) and open(port_file).read().strip():
                break
            time.sleep(0.1)
        port = int(open(port_file).read())
        while request(port, "GET", "/v1/health")[0] != 200:
            time.sleep(0.1)
        out = {"cases": len(cases)}
        status, _, data = request(port, "PUT", "/v1/scenes/bench", body, timeout=60)
        if status not in (200, 201):
            sys.exit("scene upload: %d %s" % (status, data[:200]))
        if args.replace_depth:
            frame, headers = depth_frame()
            prepare = []
            for _ in range(args.replace_depth):
                status, _, data = request(port, "PUT", "/v1/scenes/camera", frame,
                                          content_type="application/octet-stream", extra_headers=headers)
                if status not in (200, 201):
                    sys.exit("depth upload: %d %s" % (status, data[:200]))
                prepare.append(json.loads(data)["prepare_ms"])
            out["prepare_ms"] = summary("prepare", prepare, ["ok"] * len(prepare))
        for mode in ("auto", "none"):
            times, statuses = [], []
            for c in cases:
                req = {"start": {"id": c["start_id"]}, "goal": {"point": c["goal"]}, "scene": "bench",
                       "options": {"refine": mode}}
                t0 = time.perf_counter()
                status, _, data = request(port, "POST", "/v1/plan", req, timeout=60)
                times.append(1000 * (time.perf_counter() - t0))
                statuses.append(json.loads(data).get("status", str(status)) if data else str(status))
            out[mode] = summary(mode, times, statuses)
        if args.json:
            with open(args.json, "w") as f:
                json.dump(out, f, indent=1)
    finally:
        server.terminate()
        server.wait()


if __name__ == "__main__":
    main()
