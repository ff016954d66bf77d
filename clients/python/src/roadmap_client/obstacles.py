"""Obstacles of a query (docs/http.md, "Obstacles"), checked on construction against the server's rules:
finite numbers, coordinates within 1000 m, sizes positive and at most 100 m, a nonzero quaternion of
components within 1e3, 3-vectors. A bad value raises InvalidRequest naming the field (as the server names
it, e.g. `half_extents[1]`); nothing is sent. Values are stored as tuples of floats (frozen: a checked
obstacle stays valid)."""
import math
import numbers
from dataclasses import dataclass
from typing import Any, Optional, Sequence, Tuple

from .errors import InvalidRequest

COORDINATE_LIMIT = 1000.0        # |x| of every point (src/api/request_fields.h, pointField)
SIZE_LIMIT = 100.0               # radius, half extents: (0, 100] m
QUATERNION_COMPONENT_LIMIT = 1e3
QUATERNION_MIN_NORM = 1e-9
MAX_POINTS = 100000              # the server's default --max-points (all clouds of one query)
MAX_OBSTACLES = 64               # the server's default --max-obstacles

Vec3 = Tuple[float, float, float]


def _number(value: Any, name: str, low: float, high: float) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InvalidRequest(name, "must be a number, got %r" % (value,))
    v = float(value)
    if not math.isfinite(v):
        raise InvalidRequest(name, "must be a finite number, got %r" % v)
    if v < low or v > high:
        raise InvalidRequest(name, "must lie in [%r, %r], got %r" % (low, high, v))
    return v


def _size(value: Any, name: str) -> float:
    v = _number(value, name, 0.0, SIZE_LIMIT)
    if not v > 0:
        raise InvalidRequest(name, "must be positive, got %r" % v)
    return v


def _array(value: Any, name: str, length: int, what: str) -> Sequence[Any]:
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != length:
        raise InvalidRequest(name, "must be %s" % what)
    return list(value)


def _point(value: Any, name: str) -> Vec3:
    items = _array(value, name, 3, "an array of 3 numbers [x, y, z]")
    return tuple(_number(x, "%s[%d]" % (name, k), -COORDINATE_LIMIT, COORDINATE_LIMIT)
                 for k, x in enumerate(items))  # type: ignore[return-value]


def _set(obj: Any, **values: Any) -> None:
    for k, v in values.items():
        object.__setattr__(obj, k, v)


@dataclass(frozen=True)
class Sphere:
    """A ball: every point within `radius` of `center`."""
    center: Sequence[float]
    radius: float

    def __post_init__(self):
        _set(self, center=_point(self.center, "center"), radius=_size(self.radius, "radius"))

    def to_json(self) -> dict:
        return {"type": "sphere", "center": list(self.center), "radius": self.radius}


@dataclass(frozen=True)
class Box:
    """A box of `half_extents` in its own frame, centred at `center` and rotated into the world by the
    quaternion `rotation` [w, x, y, z] (the server normalizes it; None is the identity)."""
    center: Sequence[float]
    half_extents: Sequence[float]
    rotation: Optional[Sequence[float]] = None

    def __post_init__(self):
        half = _array(self.half_extents, "half_extents", 3, "an array of 3 numbers")
        _set(self, center=_point(self.center, "center"),
             half_extents=tuple(_size(h, "half_extents[%d]" % k) for k, h in enumerate(half)))
        if self.rotation is not None:
            q = _array(self.rotation, "rotation", 4, "a quaternion [w, x, y, z]")
            q = tuple(_number(c, "rotation[%d]" % k, -QUATERNION_COMPONENT_LIMIT, QUATERNION_COMPONENT_LIMIT)
                      for k, c in enumerate(q))
            if not math.sqrt(sum(c * c for c in q)) > QUATERNION_MIN_NORM:
                raise InvalidRequest("rotation", "must be a nonzero quaternion [w, x, y, z], got %r" % (list(q),))
            _set(self, rotation=q)

    def to_json(self) -> dict:
        out = {"type": "box", "center": list(self.center), "half_extents": list(self.half_extents)}
        if self.rotation is not None:
            out["rotation"] = list(self.rotation)
        return out


@dataclass(frozen=True)
class Capsule:
    """Every point within `radius` of the segment a-b (a = b is a sphere)."""
    a: Sequence[float]
    b: Sequence[float]
    radius: float

    def __post_init__(self):
        _set(self, a=_point(self.a, "a"), b=_point(self.b, "b"), radius=_size(self.radius, "radius"))

    def to_json(self) -> dict:
        return {"type": "capsule", "a": list(self.a), "b": list(self.b), "radius": self.radius}


@dataclass(frozen=True)
class Points:
    """A point cloud: a ball of `radius` around every point. An empty cloud is valid and avoids nothing.
    At most MAX_POINTS points (the server's default limit over all clouds of a query)."""
    points: Sequence[Sequence[float]]
    radius: float

    def __post_init__(self):
        if isinstance(self.points, (str, bytes)) or not hasattr(self.points, "__len__"):
            raise InvalidRequest("points", "must be an array of [x, y, z] points")
        if len(self.points) > MAX_POINTS:
            raise InvalidRequest("points", "holds %d points, at most %d are accepted" % (len(self.points), MAX_POINTS),
                                 "too_many_points")
        _set(self, points=tuple(_point(p, "points[%d]" % i) for i, p in enumerate(self.points)),
             radius=_size(self.radius, "radius"))

    def to_json(self) -> dict:
        return {"type": "points", "points": [list(p) for p in self.points], "radius": self.radius}


def check_obstacles(obstacles: Sequence[Any], max_obstacles: Optional[int], max_points: Optional[int]) -> None:
    """The per-query limits (None: not checked here), named as the server names them."""
    if max_obstacles is not None and len(obstacles) > max_obstacles:
        raise InvalidRequest("obstacles", "holds %d entries, at most %d" % (len(obstacles), max_obstacles),
                             "too_many_obstacles")
    total = 0
    for k, o in enumerate(obstacles):
        total += _cloud_size(o)
        if max_points is not None and total > max_points:
            raise InvalidRequest("obstacles[%d].points" % k, "brings the query's cloud points to %d, at most %d "
                                 "are accepted" % (total, max_points), "too_many_points")


def _cloud_size(o: Any) -> int:
    """Points of a typed cloud, or of an untyped one (models.Obstacle, a dict) of type "points"."""
    if isinstance(o, Points):
        return len(o.points)
    fields = o if isinstance(o, dict) else getattr(o, "fields", None)
    if isinstance(fields, dict) and fields.get("type") == "points" and isinstance(fields.get("points"), list):
        return len(fields["points"])
    return 0
