"""An independent model of a robot for the tests (docs/spec.md 1, 2, 3): the valid section samples of a
discretization, the decoding of configuration ids, the closed-form kinematics and points along the backbone.
Written from the spec, sharing no code with the product."""
import math


def section_samples(robot, disc):
    """The valid (l1, l2) samples of a section in ordinal order (row-major in j1, j2; docs/spec.md 2)."""
    n, lo, hi = disc["samples_per_actuator"], disc["length_min"], disc["length_max"]
    e = robot["ellipse"]
    grid = [lo + (hi - lo) * j / (n - 1) for j in range(n)]
    out = []
    for l1 in grid:
        for l2 in grid:
            g = e["a"] * l1 * l1 + e["b"] * l1 * l2 + e["c"] * l2 * l2 + e["d"] * l1 + e["e"] * l2 + e["f"]
            if g >= 0:
                out.append((l1, l2))
    return out


def lengths_of(config_id, samples):
    """[[l1, l2], x 3] of a configuration id (id = (s1 n + s2) n + s3)."""
    n = len(samples)
    s3, rest = config_id % n, config_id // n
    s2, s1 = rest % n, rest // n
    return [list(samples[s]) for s in (s1, s2, s3)]


def _versine_over_x(x):
    return x * (0.5 - x * x * (1 / 24 - x * x / 720)) if abs(x) < 1e-3 else 2 * math.sin(0.5 * x) ** 2 / x


def _sinc(x):
    return 1 - x * x * (1 / 6 - x * x / 120) if abs(x) < 1e-3 else math.sin(x) / x


def _mat_vec(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def _mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def backbone(lengths, robot, per_section=24, per_joint=6):
    """Points along the three arcs and joint segments of a configuration, and its tip."""
    R, p = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]], [0.0, 0.0, 0.0]
    pts = [p]
    for l1, l2 in ((s[0], s[1]) for s in lengths):
        theta = math.atan2(math.sqrt(3) * l2, 2 * l1 - l2)
        phi = 2 * math.sqrt(l1 * l1 - l1 * l2 + l2 * l2) / (robot["r"] * math.sqrt(3))
        L, c, s = robot["L"], math.cos(theta), math.sin(theta)
        base = p
        for k in range(1, per_section + 1):
            xi = k / per_section
            radial = L * xi * _versine_over_x(xi * phi)
            q = _mat_vec(R, [radial * c, radial * s, L * xi * _sinc(xi * phi)])
            pts.append([base[i] + q[i] for i in range(3)])
        end = pts[-1]
        ca, sa = math.cos(phi), math.sin(phi)
        bend = [[1 + c * c * (ca - 1), c * s * (ca - 1), c * sa], [c * s * (ca - 1), 1 + s * s * (ca - 1), s * sa],
                [-c * sa, -s * sa, ca]]
        R = _mat_mul(R, bend)
        sigma = robot.get("sigma", 0.0)
        p = [end[i] + sigma * R[i][2] for i in range(3)]
        for k in range(1, per_joint + 1):
            pts.append([end[i] + (p[i] - end[i]) * k / per_joint for i in range(3)])
        g = robot.get("gamma", 0.0)
        R = _mat_mul(R, [[math.cos(g), -math.sin(g), 0], [math.sin(g), math.cos(g), 0], [0, 0, 1]])
    return pts, p


def tip(lengths, robot):
    return backbone(lengths, robot, per_section=1, per_joint=1)[1]


def cube_of(point, d):
    return [math.floor(x / d) for x in point]


def min_sphere_clearance(waypoints, robot, center, radius, steps=40, per_section=12):
    """The smallest distance from the backbone to a sphere's surface along the motion through the waypoints
    (lengths interpolated linearly, docs/spec.md 10.1), sampled densely."""
    worst = float("inf")
    for a, b in zip(waypoints, waypoints[1:]):
        for k in range(steps + 1):
            u = k / steps
            q = [[a[s][j] + u * (b[s][j] - a[s][j]) for j in range(2)] for s in range(3)]
            for pt in backbone(q, robot, per_section=per_section, per_joint=3)[0]:
                worst = min(worst, math.dist(pt, center) - radius)
    return worst
