#!/usr/bin/env python3
"""Writes tests/fixtures/sensors/ from PCL's test data (a checkout of github.com/PointCloudLibrary/pcl).

    scripts/sensor_fixtures.py PCL_CHECKOUT [--commit REV]

A Kinect frame of PCL's grabber sequences: its 640x480 depth (PCLZF: LZF-compressed uint16 millimetres) is
cropped to 160x120 pixels and written raw; PCL's organized cloud of the same frame (a binary_compressed PCD)
gives the x y z of every 4th pixel of every 4th row of the crop, the expectation of the depth projection. Two small PCD files are copied
as they are. The LZF decoder is the tests' own (tests/integration/sensor_files.py; the server has another).
"""
import json
import os
import struct
import subprocess
import sys

FRAME = "frame_20121214T142256.332395"
CROP = (240, 180, 160, 120)  # u0, v0, width, height
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "tests", "fixtures", "sensors")
sys.path.insert(0, os.path.join(ROOT, "tests", "integration"))
from sensor_files import lzf_decompress  # noqa: E402


def show(checkout, rev, path):
    return subprocess.run(["git", "-C", checkout, "show", "%s:%s" % (rev, path)], check=True,
                          capture_output=True).stdout


def main():
    checkout = sys.argv[1]
    rev = sys.argv[sys.argv.index("--commit") + 1] if "--commit" in sys.argv else "HEAD"
    os.makedirs(OUT, exist_ok=True)
    depth = show(checkout, rev, "test/grabber_sequences/pclzf/%s_depth.pclzf" % FRAME)
    assert depth[:5] == b"PCLZF"
    width, height = struct.unpack_from("<II", depth, 5)
    kind = depth[13:29].decode().strip()
    compressed, plain = struct.unpack_from("<II", depth, 29)
    assert (width, height, kind, plain) == (640, 480, "depth16", 640 * 480 * 2)
    pixels = lzf_decompress(depth[37:37 + compressed], plain)
    u0, v0, w, h = CROP
    crop = b"".join(pixels[2 * ((v0 + v) * width + u0):2 * ((v0 + v) * width + u0 + w)] for v in range(h))
    with open(os.path.join(OUT, "kinect_depth_160x120.u16"), "wb") as f:
        f.write(crop)
    cloud = show(checkout, rev, "test/grabber_sequences/pcd/%s.pcd" % FRAME)
    header_end = cloud.index(b"DATA binary_compressed\n") + len(b"DATA binary_compressed\n")
    assert b"FIELDS x y z rgba" in cloud[:header_end] and b"WIDTH 640" in cloud[:header_end]
    compressed, plain = struct.unpack_from("<II", cloud, header_end)
    fields = lzf_decompress(cloud[header_end + 8:header_end + 8 + compressed], plain)
    n = 640 * 480
    axes = [struct.unpack_from("<%df" % n, fields, 4 * n * a) for a in range(3)]
    points = []  # every 4th pixel of every 4th row of the crop, from its corner (stride 4)
    for v in range(0, h, 4):
        for u in range(0, w, 4):
            i = (v0 + v) * 640 + u0 + u
            xyz = [axes[a][i] for a in range(3)]
            points.append(None if any(c != c for c in xyz) else [float("%.8g" % c) for c in xyz])
    with open(os.path.join(OUT, "kinect_crop_pcl_points.json"), "w") as f:
        json.dump({"frame": FRAME, "crop": CROP, "stride": 4, "points": points}, f, separators=(",", ":"))
    for name in ("milk.pcd", "bun0.pcd"):
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(show(checkout, rev, "test/" + name))


if __name__ == "__main__":
    main()
