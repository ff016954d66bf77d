"""A robot's geometry and sampling per section (docs/spec.md 1, 2; docs/http.md, "Robots").

A robot description has one of two forms: the legacy form (top-level L, r, sigma, gamma, ellipse: three
identical sections) or the sectioned form ("sections": 1 to 5 entries, base to tip). robot_sections() reads
either into one Section per section; the kinematics below then hold for any number of sections."""
import math
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Sequence, Tuple

MAX_SECTIONS = 5
LEGACY_SECTIONS = 3
MODEL_FIELDS = ("L", "r", "sigma", "gamma", "ellipse")
DEFAULT_ELLIPSE = {"a": -0.5766, "b": 0.5789, "c": -0.5766, "d": 0.0, "e": 0.0, "f": 0.0007}
PER_SECTION_DISCRETIZATION = ("samples_per_actuator", "length_min", "length_max")
DEFAULT_DISCRETIZATION = {"samples_per_actuator": 32, "length_min": -0.0392, "length_max": 0.0392, "cube_size": 0.01}


@dataclass(frozen=True)
class Section:
    """One section and the joint after it (sigma, gamma); defaults of docs/spec.md 1."""
    L: float = 0.15
    r: float = 0.0125
    sigma: float = 0.0
    gamma: float = 0.0
    ellipse: Dict[str, float] = field(default_factory=lambda: dict(DEFAULT_ELLIPSE))

    @classmethod
    def from_json(cls, j: Mapping[str, Any], where: str) -> "Section":
        if not isinstance(j, Mapping):
            raise ValueError("%s must be an object" % where)
        unknown = sorted(set(j) - set(MODEL_FIELDS))
        if unknown:
            raise ValueError("%s.%s is not a field of a section" % (where, unknown[0]))
        values = {}
        for key in ("L", "r", "sigma", "gamma"):
            if key in j:
                values[key] = _number(j[key], "%s.%s" % (where, key))
        ellipse, given = dict(DEFAULT_ELLIPSE), j.get("ellipse", {})
        if not isinstance(given, Mapping):
            raise ValueError("%s.ellipse must be an object" % where)
        for key, v in given.items():
            if key not in ellipse:
                raise ValueError("%s.ellipse.%s is not an ellipse coefficient" % (where, key))
            ellipse[key] = _number(v, "%s.ellipse.%s" % (where, key))
        return cls(ellipse=ellipse, **values)


def robot_sections(robot: Mapping[str, Any]) -> List[Section]:
    """The sections of a robot description or of an answer's `robot`, base to tip, in either form: the legacy
    form is three copies of its one section. Raises ValueError naming the field for `sections` beside a
    top-level model field, no or more than five sections, or a value that is not a number."""
    if "sections" not in robot:
        return [Section.from_json({k: robot[k] for k in MODEL_FIELDS if k in robot}, "robot")] * LEGACY_SECTIONS
    mixed = [k for k in MODEL_FIELDS if k in robot]
    if mixed:
        raise ValueError("%s: a description with sections has no top-level %s" % (mixed[0], "/".join(MODEL_FIELDS)))
    sections = robot["sections"]
    if not isinstance(sections, list) or not 1 <= len(sections) <= MAX_SECTIONS:
        raise ValueError("sections must be an array of 1 to %d sections" % MAX_SECTIONS)
    return [Section.from_json(s, "sections[%d]" % i) for i, s in enumerate(sections)]


def section_discretization(discretization: Mapping[str, Any], sections: int) -> List[Dict[str, Any]]:
    """samples_per_actuator, length_min and length_max of each section: a single value applies to every
    section, an array holds one per section (its length must be `sections`)."""
    out = [{} for _ in range(sections)]
    for key in PER_SECTION_DISCRETIZATION:
        value = discretization.get(key, DEFAULT_DISCRETIZATION[key])
        if isinstance(value, list):
            if len(value) != sections:
                raise ValueError("discretization.%s has %d values for %d sections" % (key, len(value), sections))
        else:
            value = [value] * sections
        for d, v in zip(out, value):
            d[key] = v
    return out


def joint_names(sections: int) -> List[str]:
    """The trajectory's joint names: s1.l1, s1.l2, s1.l3, ..., sN.l3."""
    return ["s%d.l%d" % (i, j) for i in range(1, sections + 1) for j in (1, 2, 3)]


def config_id(ordinals: Sequence[int], samples_per_section: Sequence[int]) -> int:
    """A configuration's id from its sections' sample ordinals: mixed radix, section 1 most significant."""
    if len(ordinals) != len(samples_per_section):
        raise ValueError("%d ordinals for %d sections" % (len(ordinals), len(samples_per_section)))
    out = 0
    for s, n in zip(ordinals, samples_per_section):
        if not 0 <= s < n:
            raise ValueError("ordinal %d outside [0, %d)" % (s, n))
        out = out * n + s
    return out


def config_ordinals(config: int, samples_per_section: Sequence[int]) -> List[int]:
    """The inverse of config_id: each section's sample ordinal, base to tip."""
    out = []
    for n in reversed(samples_per_section):
        config, s = divmod(config, n)
        out.append(s)
    if config:
        raise ValueError("id beyond the product of the sections' sample counts")
    return out[::-1]


# ---- kinematics (docs/spec.md 1) ----

def arc(l1: float, l2: float, r: float) -> Tuple[float, float]:
    """(theta, phi) of a section from its actuator lengths l1, l2."""
    return math.atan2(math.sqrt(3) * l2, 2 * l1 - l2), 2 * math.sqrt(l1 * l1 - l1 * l2 + l2 * l2) / (r * math.sqrt(3))


def backbone(sections: Sequence[Section], lengths: Sequence[Sequence[float]], per_section: int = 10):
    """(points, tip, tangent) of a configuration: the base, then per_section points along each section (the
    API's backbone for per_section 10), the tip (after the last joint) and the tip frame's z axis."""
    if len(lengths) != len(sections):
        raise ValueError("lengths has %d sections, the robot %d" % (len(lengths), len(sections)))
    R, p = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], [0.0, 0.0, 0.0]
    points = [p]
    for sec, ls in zip(sections, lengths):
        theta, phi = arc(ls[0], ls[1], sec.r)
        c, s = math.cos(theta), math.sin(theta)
        for k in range(1, per_section + 1):
            xi = k / per_section
            radial = sec.L * xi * _versine_over_x(xi * phi)
            q = [radial * c, radial * s, sec.L * xi * _sinc(xi * phi)]
            points.append([p[i] + sum(R[i][m] * q[m] for m in range(3)) for i in range(3)])
        cam1, sa = -2 * math.sin(0.5 * phi) ** 2, math.sin(phi)
        bend = [[1 + c * c * cam1, c * s * cam1, c * sa], [c * s * cam1, 1 + s * s * cam1, s * sa], [-c * sa, -s * sa, math.cos(phi)]]
        R = _mul(R, bend)
        p = [points[-1][i] + sec.sigma * R[i][2] for i in range(3)]
        cg, sg = math.cos(sec.gamma), math.sin(sec.gamma)
        R = _mul(R, [[cg, -sg, 0.0], [sg, cg, 0.0], [0.0, 0.0, 1.0]])
    return points, p, [R[0][2], R[1][2], R[2][2]]


def _number(v, where):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError("%s must be a finite number, got %r" % (where, v))
    return float(v)


def _versine_over_x(x):
    return x * (0.5 - x * x * (1 / 24 - x * x / 720)) if abs(x) < 1e-3 else 2 * math.sin(0.5 * x) ** 2 / x


def _sinc(x):
    return 1 - x * x * (1 / 6 - x * x * (1 / 120 - x * x / 5040)) if abs(x) < 1e-3 else math.sin(x) / x


def _mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
