#!/usr/bin/env python3
"""A PCD file (ascii, binary or binary_compressed; fields x y z) as a scene body for PUT /v1/scenes/{name} or
roadmap-bench --scene: {"obstacles": [{"type": "points", "points": [...], "radius": R}]}.

The frame is placed as a camera above and beside the arm looks at its table: the optical axis (the frame's
z, x to the right, y down) runs from --eye towards --target, and the frame's median depth lands on --target.
Points that are not finite are dropped; the rest are subsampled evenly (in file order) to --max-points.

  scripts/pcd_scene.py frame.pcd scene.json [--max-points 150000] [--eye X Y Z] [--target X Y Z] [--radius R]
"""
import argparse
import json
import math
import os
import struct
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests", "integration"))
from sensor_files import lzf_decompress  # noqa: E402  (the tests' own decoder; the server has another)


def read_pcd(path):
    with open(path, "rb") as f:
        raw = f.read()
    header, at = {}, 0
    while True:
        end = raw.index(b"\n", at)
        line = raw[at:end].decode("ascii").strip()
        at = end + 1
        if not line or line.startswith("#"):
            continue
        key, *values = line.split()
        header[key.upper()] = values
        if key.upper() == "DATA":
            break
    fields, sizes, types = header["FIELDS"], [int(s) for s in header["SIZE"]], header["TYPE"]
    counts = [int(c) for c in header.get("COUNT", ["1"] * len(fields))]
    n = int(header["POINTS"][0])
    kind = header["DATA"][0]
    for axis in "xyz":
        if axis not in fields:
            sys.exit("%s: no field %s" % (path, axis))
    want = [fields.index(a) for a in "xyz"]
    if any(types[k] != "F" or sizes[k] != 4 for k in want):
        sys.exit("%s: x, y and z must be 4-byte floats" % path)
    if kind == "ascii":
        rows = raw[at:].decode("ascii").split("\n")
        column = [sum(counts[:k]) for k in want]
        return [tuple(float(r.split()[c]) for c in column) for r in rows if r.strip()][:n]
    point_size = sum(s * c for s, c in zip(sizes, counts))
    if kind == "binary":
        offsets = [sum(sizes[j] * counts[j] for j in range(k)) for k in want]
        body = raw[at:at + n * point_size]
        return [tuple(struct.unpack_from("<f", body, i * point_size + o)[0] for o in offsets) for i in range(n)]
    if kind == "binary_compressed":
        packed, size = struct.unpack_from("<II", raw, at)
        body = lzf_decompress(raw[at + 8:at + 8 + packed], size)
        # Field by field: each field's values for every point, one after the other.
        starts = [n * sum(sizes[j] * counts[j] for j in range(k)) for k in want]
        columns = [struct.unpack_from("<%df" % n, body, s) for s in starts]
        return list(zip(*columns))
    sys.exit("%s: DATA %s is not read" % (path, kind))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("pcd")
    ap.add_argument("out")
    ap.add_argument("--max-points", type=int, default=150000)
    ap.add_argument("--eye", type=float, nargs=3, default=[0.75, -0.55, 0.65])
    ap.add_argument("--target", type=float, nargs=3, default=[0.0, 0.0, -0.12])
    ap.add_argument("--radius", type=float, default=0.005, help="each point's ball, metres")
    a = ap.parse_args()
    pts = [p for p in read_pcd(a.pcd) if all(math.isfinite(c) for c in p)]
    if not pts:
        sys.exit("%s: no finite point" % a.pcd)
    if len(pts) > a.max_points > 0:
        pts = [pts[k * len(pts) // a.max_points] for k in range(a.max_points)]
    depth = sorted(p[2] for p in pts)[len(pts) // 2]
    fwd = [t - e for t, e in zip(a.target, a.eye)]
    norm = math.sqrt(sum(c * c for c in fwd))
    fwd = [c / norm for c in fwd]
    right = [fwd[1], -fwd[0], 0.0]  # forward x up
    rn = math.sqrt(sum(c * c for c in right))
    right = [c / rn for c in right]
    down = [fwd[1] * right[2] - fwd[2] * right[1], fwd[2] * right[0] - fwd[0] * right[2],
            fwd[0] * right[1] - fwd[1] * right[0]]
    origin = [t - depth * f for t, f in zip(a.target, fwd)]
    world = [[round(origin[k] + right[k] * x + down[k] * y + fwd[k] * z, 4) for k in range(3)] for x, y, z in pts]
    with open(a.out, "w") as f:
        json.dump({"obstacles": [{"type": "points", "points": world, "radius": a.radius}]}, f, separators=(",", ":"))
    print("%s: %d points, median depth %.3f m" % (a.out, len(world), depth), file=sys.stderr)


if __name__ == "__main__":
    main()
