"""Sensor data for the tests, made and read here without the server's code: depth frames, PCD files, LZF."""
import base64
import math
import struct


def lzf_decompress(data, size):
    out = bytearray()
    i = 0
    while i < len(data):
        ctrl = data[i]
        i += 1
        if ctrl < 32:
            out += data[i:i + ctrl + 1]
            i += ctrl + 1
            continue
        n = ctrl >> 5
        if n == 7:
            n += data[i]
            i += 1
        ref = len(out) - ((ctrl & 31) << 8) - data[i] - 1
        i += 1
        for k in range(n + 2):
            out.append(out[ref + k])
    assert len(out) == size
    return bytes(out)


def lzf_compress(data):
    """Literal runs and back references found through a dictionary of the last position of each 3 bytes."""
    out, lit, last = bytearray(), bytearray(), {}

    def flush():
        for at in range(0, len(lit), 32):
            chunk = lit[at:at + 32]
            out.append(len(chunk) - 1)
            out.extend(chunk)
        lit.clear()

    i = 0
    while i < len(data):
        key = data[i:i + 3]
        ref = last.get(key) if len(key) == 3 else None
        last[key] = i
        if ref is None or i - ref > 8192:
            lit.append(data[i])
            i += 1
            continue
        n = 0
        while n < 264 and i + n < len(data) and data[ref + n] == data[i + n]:
            n += 1
        flush()
        off, ln = i - ref - 1, n - 2
        if ln < 7:
            out.append(ln << 5 | off >> 8)
        else:
            out += bytes([7 << 5 | off >> 8, ln - 7])
        out.append(off & 0xff)
        i += n
    flush()
    return bytes(out)


def read_pcd(data):
    """The finite x y z of a PCD file (any DATA kind), as floats, in file order."""
    end = data.index(b"\nDATA ") + 1
    nl = data.index(b"\n", end)
    head = {}
    for line in data[:end].decode().splitlines():
        if line and not line.startswith("#"):
            key, *values = line.split()
            head[key] = values
    kind = data[end:nl].split()[1].decode()
    body = data[nl + 1:]
    names, sizes, types = head["FIELDS"], [int(s) for s in head["SIZE"]], head["TYPE"]
    counts = [int(c) for c in head.get("COUNT", ["1"] * len(names))]
    n = int(head["POINTS"][0])
    fmt = {("F", 4): "f", ("F", 8): "d", ("U", 1): "B", ("U", 2): "H", ("U", 4): "I", ("I", 1): "b",
           ("I", 2): "h", ("I", 4): "i", ("F", 2): "e", ("U", 8): "Q", ("I", 8): "q"}
    cols = {}
    if kind == "ascii":
        rows = [r.split() for r in body.decode().splitlines() if r.strip()]
        at = 0
        for name, s, c in zip(names, sizes, counts):
            cols[name] = [f32(float(r[at])) if s == 4 else float(r[at]) for r in rows]  # F 4 is a float
            at += c
    elif kind == "binary":
        step = sum(s * c for s, c in zip(sizes, counts))
        at = 0
        for name, s, t, c in zip(names, sizes, types, counts):
            cols[name] = [struct.unpack_from("<" + fmt[(t, s)], body, i * step + at)[0] for i in range(n)]
            at += s * c
    else:
        compressed, plain = struct.unpack_from("<II", body)
        fields = lzf_decompress(body[8:8 + compressed], plain)
        at = 0
        for name, s, t, c in zip(names, sizes, types, counts):
            cols[name] = list(struct.unpack_from("<%d%s" % (n, fmt[(t, s)]), fields, at)) if c == 1 else None
            at += n * s * c
    pts = zip(cols["x"], cols["y"], cols["z"])
    return [list(p) for p in pts if all(math.isfinite(v) for v in p)]


def write_pcd(points, kind):
    """x y z (F 4), an rgb (U 4) and an intensity (F 8, COUNT 2) per point; NaN coordinates as given."""
    head = ("# written by the tests\nVERSION 0.7\nFIELDS x rgb y z intensity\nSIZE 4 4 4 4 8\nTYPE F U F F F\n"
            "COUNT 1 1 1 1 2\nWIDTH %d\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n"
            % (len(points), len(points), kind)).encode()
    if kind == "ascii":
        return head + "".join("%r 4278190335 %r %r 0.5 2.25\n" % (x, y, z) for x, y, z in points).encode()
    if kind == "binary":
        return head + b"".join(struct.pack("<fIffdd", x, 0xff0000ff, y, z, 0.5, 2.25) for x, y, z in points)
    n = len(points)
    fields = (struct.pack("<%df" % n, *[p[0] for p in points]) + struct.pack("<%dI" % n, *([7] * n)) +
              struct.pack("<%df" % n, *[p[1] for p in points]) + struct.pack("<%df" % n, *[p[2] for p in points]) +
              struct.pack("<%dd" % (2 * n), *([0.5, 2.25] * n)))
    packed = lzf_compress(fields)
    return head + struct.pack("<II", len(packed), len(fields)) + packed


def f32(v):
    return struct.unpack("<f", struct.pack("<f", v))[0]


def b64(data):
    return base64.b64encode(data).decode()


def project_identity(depth_units, width, height, fx, fy, cx, cy, scale, position, stride=1,
                     min_depth=0.0, max_depth=math.inf):
    """The pinhole projection with the camera's axes those of the base frame (orientation [1, 0, 0, 0])."""
    out = []
    for v in range(0, height, stride):
        for u in range(0, width, stride):
            z = depth_units[v * width + u] * scale
            if z > 0 and min_depth <= z <= max_depth:
                out.append([(u - cx) * z / fx + position[0], (v - cy) * z / fy + position[1], z + position[2]])
    return out
