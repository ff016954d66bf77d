"""An independent model of a robot for the tests (docs/spec.md 1, 2, 3, 4.6): the valid section samples of a
discretization, the decoding of configuration ids, the closed-form kinematics, points along the backbone and
the edge metrics, for an arm of n sections each with its own geometry. Written from the spec, sharing no code
with the product.

A robot is one section's geometry (a dict of L, r, sigma, gamma, ellipse: every section of the configuration
has it, the legacy form), a description with `sections`, or a list of section dicts."""
import math

DEFAULT_SECTION = {"L": 0.15, "r": 0.0125, "sigma": 0.0, "gamma": 0.0,
                   "ellipse": {"a": -0.5766, "b": 0.5789, "c": -0.5766, "d": 0.0, "e": 0.0, "f": 0.0007}}
DEFAULT_DISCRETIZATION = {"samples_per_actuator": 32, "length_min": -0.0392, "length_max": 0.0392,
                          "cube_size": 0.01}


def complete_section(given):
    """A section's geometry with the defaults of docs/spec.md 1 filled in (coefficient by coefficient)."""
    out = dict(DEFAULT_SECTION, **{k: v for k, v in given.items() if k in DEFAULT_SECTION})
    out["ellipse"] = dict(DEFAULT_SECTION["ellipse"], **given.get("ellipse", {}))
    return out


def sections_of(robot, count=None):
    """The complete geometry of each section: `count` copies of a single section (3 when not given), or the
    description's own `sections`."""
    if isinstance(robot, (list, tuple)):
        listed = list(robot)
    elif "sections" in robot:
        listed = robot["sections"]
    else:
        listed = [robot] * (3 if count is None else count)
    if count is not None and len(listed) != count:
        raise ValueError("%d sections given for a configuration of %d" % (len(listed), count))
    return [complete_section(s) for s in listed]


def section_discretizations(description):
    """One {samples_per_actuator, length_min, length_max, cube_size} a section of a description whose
    discretization fields are each a scalar (every section) or an array of one value a section."""
    n = len(sections_of(description))
    disc = dict(DEFAULT_DISCRETIZATION, **description.get("discretization", {}))
    out = []
    for i in range(n):
        one = {}
        for key, value in disc.items():
            if isinstance(value, list):
                if len(value) != n:
                    raise ValueError("discretization.%s has %d entries for %d sections" % (key, len(value), n))
                value = value[i]
            one[key] = value
        out.append(one)
    return out


def section_samples(robot, disc):
    """The valid (l1, l2) samples of a section in ordinal order (row-major in j1, j2; docs/spec.md 2)."""
    n, lo, hi = disc["samples_per_actuator"], disc["length_min"], disc["length_max"]
    e = complete_section(robot)["ellipse"]
    grid = [lo + (hi - lo) * j / (n - 1) for j in range(n - 1)] + [hi]  # the last sample is the range's end
    out = []
    for l1 in grid:
        for l2 in grid:
            g = e["a"] * l1 * l1 + e["b"] * l1 * l2 + e["c"] * l2 * l2 + e["d"] * l1 + e["e"] * l2 + e["f"]
            if g >= 0:
                out.append((l1, l2))
    return out


def arm_samples(description):
    """Each section's valid samples, base to tip, for a description (either form)."""
    return [section_samples(s, d) for s, d in zip(sections_of(description), section_discretizations(description))]


def _per_section(samples):
    """A list of one sample list a section; a single sample list stands for three identical sections."""
    return [samples] * 3 if samples and isinstance(samples[0][0], (int, float)) else samples


def configurations(samples):
    return math.prod(len(s) for s in _per_section(samples))


def ordinals_of(config_id, samples):
    """Each section's sample ordinal of an id (mixed radix, section 1 most significant)."""
    per = _per_section(samples)
    if not 0 <= config_id < configurations(per):
        raise ValueError("id %d outside [0, %d)" % (config_id, configurations(per)))
    out = []
    for s in reversed(per):
        config_id, o = divmod(config_id, len(s))
        out.append(o)
    return out[::-1]


def id_of(ordinals, samples):
    config_id = 0
    for o, s in zip(ordinals, _per_section(samples)):
        config_id = config_id * len(s) + o
    return config_id


def lengths_of(config_id, samples):
    """[[l1, l2] a section] of a configuration id; `samples` one list a section, or one list for three identical
    sections (then id = (s1 n + s2) n + s3)."""
    per = _per_section(samples)
    return [list(per[i][o]) for i, o in enumerate(ordinals_of(config_id, per))]


def _versine_over_x(x):
    return x * (0.5 - x * x * (1 / 24 - x * x / 720)) if abs(x) < 1e-3 else 2 * math.sin(0.5 * x) ** 2 / x


def _sinc(x):
    return 1 - x * x * (1 / 6 - x * x / 120) if abs(x) < 1e-3 else math.sin(x) / x


def _mat_vec(m, v):
    return [sum(m[i][k] * v[k] for k in range(3)) for i in range(3)]


def _mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def arc(l1, l2, section):
    """(theta, phi) of a section's actuator lengths (paper eq. 3)."""
    phi = 2 * math.sqrt(max(0.0, l1 * l1 - l1 * l2 + l2 * l2)) / (section["r"] * math.sqrt(3))
    return (math.atan2(math.sqrt(3) * l2, 2 * l1 - l2) if phi > 0 else 0.0), phi


def arcs(lengths, robot):
    return [arc(q[0], q[1], s) for q, s in zip(lengths, sections_of(robot, len(lengths)))]


def backbone(lengths, robot, per_section=24, per_joint=6):
    """Points along the arcs (xi = k / per_section) and joint segments (per_joint points each; 0: none) of a
    configuration, from the origin, and its tip."""
    R, p = [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]], [0.0, 0.0, 0.0]
    pts = [p]
    for (l1, l2), section in zip(((q[0], q[1]) for q in lengths), sections_of(robot, len(lengths))):
        theta, phi = arc(l1, l2, section)
        L, c, s = section["L"], math.cos(theta), math.sin(theta)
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
        p = [end[i] + section["sigma"] * R[i][2] for i in range(3)]
        for k in range(1, per_joint + 1):
            pts.append([end[i] + (p[i] - end[i]) * k / per_joint for i in range(3)])
        g = section["gamma"]
        R = _mat_mul(R, [[math.cos(g), -math.sin(g), 0], [math.sin(g), math.cos(g), 0], [0, 0, 1]])
    return pts, p


def fk_backbone(lengths, robot):
    """The backbone /v1/fk answers: the base, then 10 points a section along its arc (1 + 10 n points)."""
    return backbone(lengths, robot, per_section=10, per_joint=0)[0]


def tip(lengths, robot):
    return backbone(lengths, robot, per_section=1, per_joint=1)[1]


def cube_of(point, d):
    return [math.floor(x / d) for x in point]


def edge_weight(a, b, robot, metric="angles"):
    """docs/spec.md 4.6 over n sections: "angles" the distance of the (theta_i, phi_i) (theta wrapped into
    (-pi, pi]), "actuator" the distance of the 3 n actuator length changes."""
    total = 0.0
    if metric == "actuator":
        for qa, qb in zip(a, b):
            d1, d2 = qb[0] - qa[0], qb[1] - qa[1]
            total += d1 * d1 + d2 * d2 + (d1 + d2) ** 2
        return math.sqrt(total)
    for (ta, pa), (tb, pb) in zip(arcs(a, robot), arcs(b, robot)):
        dt = math.remainder(ta - tb, 2 * math.pi)
        total += dt * dt + (pa - pb) ** 2
    return math.sqrt(total)


def path_cost(waypoints, robot, metric="angles"):
    """The metric summed over consecutive waypoints (lists of [l1, l2(, l3)] a section)."""
    return sum(edge_weight(a, b, robot, metric) for a, b in zip(waypoints, waypoints[1:]))


def joint_names(n):
    return ["s%d.l%d" % (i, j) for i in range(1, n + 1) for j in (1, 2, 3)]


def min_sphere_clearance(waypoints, robot, center, radius, steps=40, per_section=12):
    """The smallest distance from the backbone to a sphere's surface along the motion through the waypoints
    (lengths interpolated linearly, docs/spec.md 10.1), sampled densely."""
    worst = float("inf")
    for a, b in zip(waypoints, waypoints[1:]):
        for k in range(steps + 1):
            u = k / steps
            q = [[a[s][j] + u * (b[s][j] - a[s][j]) for j in range(2)] for s in range(len(a))]
            for pt in backbone(q, robot, per_section=per_section, per_joint=3)[0]:
                worst = min(worst, math.dist(pt, center) - radius)
    return worst
