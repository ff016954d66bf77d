"""Typed requests and answers of the HTTP API v1 (docs/http.md, schema/http/).

Requests turn into JSON with `to_json()`; answers are built from JSON with `from_json()`, keep the whole
JSON in `raw`, and ignore fields they do not know (a newer server may add some)."""
from dataclasses import dataclass, field, fields
from typing import Any, Dict, List, Optional, Sequence, Union

import math

from .errors import InvalidRequest
from .obstacles import Box, Capsule, Points, Sphere
from .robot import MAX_SECTIONS, Section, robot_sections, section_discretization

Vec3 = List[float]
SectionLengths = List[List[float]]  # one [l1, l2(, l3)] per section of the robot, base to tip (1 to 5)


# ---- requests ----

@dataclass(frozen=True)
class ConfigId:
    """A roadmap configuration by id."""
    id: int

    def to_json(self) -> dict:
        return {"id": self.id}


@dataclass(frozen=True)
class ConfigLengths:
    """A configuration by actuator lengths, snapped by the server to the nearest roadmap sample: one [l1, l2]
    (or [l1, l2, l3]) per section of the robot, base to tip. Checked when made: 1 to 5 sections of 2 or 3
    finite numbers (InvalidRequest names lengths[i] or lengths[i][k])."""
    lengths: Sequence[Sequence[float]]

    def __post_init__(self):
        if not 1 <= len(self.lengths) <= MAX_SECTIONS:
            raise InvalidRequest("lengths", "must hold 1 to %d sections, got %d" % (MAX_SECTIONS, len(self.lengths)))
        for i, s in enumerate(self.lengths):
            if not 2 <= len(s) <= 3:
                raise InvalidRequest("lengths[%d]" % i, "must be [l1, l2] or [l1, l2, l3], got %d numbers" % len(s))
            for k, v in enumerate(s):
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise InvalidRequest("lengths[%d][%d]" % (i, k), "must be a finite number, got %r" % (v,))

    def to_json(self) -> dict:
        return {"lengths": [list(s) for s in self.lengths]}


@dataclass(frozen=True)
class Point:
    """A point in metres: a goal, or a start (every usable configuration of its cube)."""
    x: float
    y: float
    z: float

    def to_json(self) -> dict:
        return {"point": [self.x, self.y, self.z]}


Config = Union[ConfigId, ConfigLengths]
Target = Union[ConfigId, ConfigLengths, Point]

DEFAULT_TOLERANCE_DEG = 10.0


@dataclass(frozen=True)
class DirectedGoal:
    """A goal (point or configuration) whose tip tangent must lie within `tolerance_deg` degrees of `direction`
    (docs/spec.md 12.4; the server's default tolerance is 10 degrees). Checked when made: InvalidRequest names
    goal.direction or goal.tolerance_deg."""
    target: Target
    direction: Sequence[float]
    tolerance_deg: Optional[float] = None

    def __post_init__(self):
        d = list(self.direction)
        if len(d) != 3:
            raise InvalidRequest("goal.direction", "must be an array of 3 numbers")
        for k, v in enumerate(d):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InvalidRequest("goal.direction[%d]" % k, "must be a finite number, got %r" % (v,))
        if math.sqrt(sum(v * v for v in d)) <= 1e-12:
            raise InvalidRequest("goal.direction", "must not be the zero vector")
        t = self.tolerance_deg
        if t is not None and (isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t)
                              or not 0 < t <= 180):
            raise InvalidRequest("goal.tolerance_deg", "must lie in (0, 180], got %r" % (t,))

    def to_json(self) -> dict:
        out = dict(self.target.to_json())
        out["direction"] = [float(v) for v in self.direction]
        if self.tolerance_deg is not None:
            out["tolerance_deg"] = float(self.tolerance_deg)
        return out


Goal = Union[ConfigId, ConfigLengths, Point, DirectedGoal]


@dataclass(frozen=True)
class Obstacle:
    """Any obstacle as its JSON fields (e.g. a kind newer than this client), sent as is, unchecked; the
    typed kinds Sphere, Box, Capsule and Points are checked when made (obstacles.py)."""
    fields: Dict[str, Any]

    def to_json(self) -> dict:
        return dict(self.fields)


@dataclass(frozen=True)
class TrajectoryOptions:
    """docs/spec.md 10.4: limits per actuator (one for all 3 n of an arm of n sections, or 3 n in joint_names
    order), sampling period, corner tolerance."""
    max_velocity: Union[float, Sequence[float]]
    max_acceleration: Union[float, Sequence[float]]
    dt: float
    path_tolerance: Optional[float] = None

    def to_json(self) -> dict:
        out = {"max_velocity": _number_or_list(self.max_velocity),
               "max_acceleration": _number_or_list(self.max_acceleration), "dt": self.dt}
        if self.path_tolerance is not None:
            out["path_tolerance"] = self.path_tolerance
        return out


@dataclass(frozen=True)
class Options:
    """Query options; None leaves the server's default."""
    metric: Optional[str] = None            # "angles" | "actuator"
    refine: Optional[str] = None            # "auto" (the server's default) | "none" | "cubes" | "free"
    max_step: Optional[int] = None
    arm_radius: Optional[float] = None
    timeout_ms: Optional[float] = None
    include_backbone: Optional[bool] = None
    trajectory: Optional[TrajectoryOptions] = None

    def to_json(self) -> dict:
        out = {}
        for name in ("metric", "refine", "max_step", "arm_radius", "timeout_ms", "include_backbone"):
            value = getattr(self, name)
            if value is not None:
                out[name] = value
        if self.trajectory is not None:
            out["trajectory"] = self.trajectory.to_json()
        return out


@dataclass(frozen=True)
class PlanRequest:
    """A request of POST /v1/plan and POST /v1/ik (IK needs a configuration as start)."""
    start: Target
    goal: Goal
    obstacles: Sequence[Union[Sphere, Box, Capsule, Points, Obstacle]] = ()
    options: Optional[Options] = None
    scene: Optional[str] = None  # an uploaded scene (RoadmapClient.put_scene) whose obstacles join these

    def to_json(self) -> dict:
        out = {"start": self.start.to_json(), "goal": self.goal.to_json()}
        if self.obstacles:
            out["obstacles"] = [o.to_json() for o in self.obstacles]
        if self.scene is not None:
            out["scene"] = self.scene
        if self.options is not None:
            out["options"] = self.options.to_json()
        return out


def _number_or_list(v):
    return float(v) if isinstance(v, (int, float)) else [float(x) for x in v]


# ---- answers ----

@dataclass
class Arc:
    theta: float
    phi: float


@dataclass
class Waypoint:
    id: Optional[int]            # None: not a roadmap sample (refined waypoints, IK iterates)
    lengths: SectionLengths      # [l1, l2, l3] per section
    arcs: List[Arc]
    tip: Vec3
    backbone: Optional[List[Vec3]] = None
    tip_tangent: Optional[Vec3] = None  # only when the goal has a direction

    @classmethod
    def from_json(cls, j: dict) -> "Waypoint":
        return cls(j.get("id"), j["lengths"], [Arc(a["theta"], a["phi"]) for a in j["arcs"]], j["tip"],
                   j.get("backbone"), j.get("tip_tangent"))


@dataclass
class TrajectoryPoint:
    t: float
    lengths: List[float]         # 3 n (n sections), in the order of Trajectory.joint_names
    velocities: List[float]
    accelerations: Optional[List[float]] = None


@dataclass
class Trajectory:
    """docs/spec.md 10.4, after ROS trajectory_msgs/JointTrajectory; the optional fields are the server's extras."""
    joint_names: List[str]
    dt: float
    duration: float
    points: List[TrajectoryPoint]
    lower_bound_s: Optional[float] = None   # no motion through the waypoints within the limits is faster
    clear: Optional[bool] = None
    min_clearance: Optional[float] = None
    corners_reduced: Optional[int] = None
    compute_ms: Optional[float] = None

    @property
    def sections(self) -> int:
        """The arm's sections: joint_names holds s1.l1, s1.l2, s1.l3, ..., sN.l3."""
        return len(self.joint_names) // 3

    @classmethod
    def from_json(cls, j: dict) -> "Trajectory":
        pts = [TrajectoryPoint(p["t"], p["lengths"], p.get("velocities", []), p.get("accelerations"))
               for p in j.get("points", [])]
        return cls(j.get("joint_names", []), j.get("dt", 0.0), j.get("duration", 0.0), pts,
                   j.get("lower_bound_s"), j.get("clear"), j.get("min_clearance"), j.get("corners_reduced"),
                   j.get("compute_ms"))


@dataclass
class PlanStats:
    """stats of a plan or IK answer; a field the answer does not carry is None (IK has no layers, a
    server without refinement no roadmap_cost, ...); fields this client does not know are in `extra`."""
    time_ms: Optional[float] = None
    layers: Optional[int] = None
    configs: Optional[int] = None
    purged: Optional[int] = None
    relaxations: Optional[int] = None
    cube_searches: Optional[int] = None
    cubes_blocked: Optional[int] = None
    roadmap_cost: Optional[float] = None
    refine_ms: Optional[float] = None
    min_clearance: Optional[float] = None
    edges_checked: Optional[int] = None
    edges_rejected: Optional[int] = None
    iterations: Optional[int] = None
    final_error: Optional[float] = None
    stage: Optional[str] = None               # mode auto: "direct" | "sampling" | "ik" | "roadmap"
    roadmap_lower_bound: Optional[float] = None
    extra: Dict[str, Any] = field(default_factory=dict)

    @classmethod
    def from_json(cls, j: dict) -> "PlanStats":
        known = {f.name for f in fields(cls)} - {"extra"}
        return cls(**{k: v for k, v in j.items() if k in known},
                   extra={k: v for k, v in j.items() if k not in known})


@dataclass
class PlanAnswer:
    """An answer of /v1/plan (status "ok" | "no_path") or /v1/ik ("ok" | "failed")."""
    status: str
    metric: str
    roadmap: str
    stats: PlanStats
    cost: Optional[float] = None
    reason: Optional[str] = None
    message: Optional[str] = None
    cube_path: List[List[int]] = field(default_factory=list)
    waypoints: List[Waypoint] = field(default_factory=list)
    trajectory: Optional[Trajectory] = None
    start: Dict[str, Any] = field(default_factory=dict)
    optimal: Optional[bool] = None            # plan answers: the exact layered optimum (refined or not)
    tip_direction: Optional[Vec3] = None         # the last waypoint's tip tangent, when the goal has a direction
    direction_error_deg: Optional[float] = None  # its angle to the goal direction
    scene: Optional[Dict[str, Any]] = None       # {"name", "version", "digest"} of the scene the query named
    raw: Dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def time_ms(self) -> Optional[float]:
        return self.stats.time_ms

    @classmethod
    def from_json(cls, j: dict) -> "PlanAnswer":
        traj = j.get("trajectory")
        return cls(status=j["status"], metric=j.get("metric", ""), roadmap=j.get("roadmap", ""),
                   stats=PlanStats.from_json(j.get("stats", {})), cost=j.get("cost"), reason=j.get("reason"),
                   message=j.get("message"), cube_path=j.get("cube_path", []),
                   waypoints=[Waypoint.from_json(w) for w in j.get("waypoints", [])],
                   trajectory=Trajectory.from_json(traj) if isinstance(traj, dict) else None,
                   start=dict(j.get("start", {})), optimal=j.get("optimal"), tip_direction=j.get("tip_direction"),
                   direction_error_deg=j.get("direction_error_deg"), scene=j.get("scene"), raw=j)


@dataclass
class TipFrame:
    """The model's tip frame: tangent (z axis, where the tip points), normal (x) and binormal (y); unit vectors."""
    tangent: Vec3
    normal: Vec3
    binormal: Vec3

    @classmethod
    def from_json(cls, j: dict) -> "TipFrame":
        return cls(j["tangent"], j["normal"], j["binormal"])


@dataclass
class FkAnswer:
    id: Optional[int]
    lengths: SectionLengths
    arcs: List[Arc]
    tip: Vec3
    cube: List[int]
    backbone: List[Vec3]
    roadmap: str
    raw: Dict[str, Any] = field(default_factory=dict, repr=False)
    tip_frame: Optional[TipFrame] = None

    @classmethod
    def from_json(cls, j: dict) -> "FkAnswer":
        frame = j.get("tip_frame")
        return cls(j.get("id"), j["lengths"], [Arc(a["theta"], a["phi"]) for a in j["arcs"]], j["tip"],
                   j.get("cube", []), j.get("backbone", []), j.get("roadmap", ""), j,
                   TipFrame.from_json(frame) if isinstance(frame, dict) else None)


@dataclass
class ReachAnswer:
    """POST /v1/reach: the tip directions the roadmap holds in the cube of a point."""
    cube: List[int]
    configs: int
    bin_directions: List[Vec3]  # fixed unit vectors (a Fibonacci sphere)
    counts: List[int]           # configurations whose tip tangent is nearest to each bin direction
    directions: List[Vec3]      # at most 256 of the tangents themselves
    roadmap: str
    raw: Dict[str, Any] = field(default_factory=dict, repr=False)

    @classmethod
    def from_json(cls, j: dict) -> "ReachAnswer":
        hist = j.get("histogram", {})
        return cls(j.get("cube", []), j.get("configs", 0), hist.get("directions", []), hist.get("counts", []),
                   j.get("directions", []), j.get("roadmap", ""), j)


@dataclass
class Health:
    ready: bool
    status: str
    roadmap: Optional[str]
    in_flight: int
    uptime_s: float
    raw: Dict[str, Any] = field(default_factory=dict, repr=False)

    @classmethod
    def from_json(cls, j: dict) -> "Health":
        return cls(bool(j.get("ready")), j.get("status", ""), j.get("roadmap"), int(j.get("in_flight", 0)),
                   float(j.get("uptime_s", 0.0)), j)


@dataclass
class SceneInfo:
    """A scene the server holds (docs/spec.md 12.2): PUT and GET /v1/scenes/NAME, and each of GET /v1/scenes."""
    name: str
    version: int
    digest: str
    obstacles: int
    points: int
    bytes: int
    prepare_ms: float
    replaced: Optional[bool] = None  # PUT only: a scene of that name was replaced
    raw: Dict[str, Any] = field(default_factory=dict, repr=False)

    @classmethod
    def from_json(cls, j: dict) -> "SceneInfo":
        return cls(j["name"], int(j["version"]), j["digest"], int(j["obstacles"]), int(j["points"]), int(j["bytes"]),
                   float(j["prepare_ms"]), j.get("replaced"), j)


@dataclass
class RobotInfo:
    """One robot of GET /v1/robots; roadmap and fingerprint are None for a robot without a complete roadmap."""
    name: str
    default: bool
    roadmap: Optional[str]
    fingerprint: Optional[str]
    ready: bool
    mapped: bool
    reason: Optional[str] = None
    raw: Dict[str, Any] = field(default_factory=dict, repr=False)

    @classmethod
    def from_json(cls, j: dict) -> "RobotInfo":
        return cls(j["name"], bool(j.get("default")), j.get("roadmap"), j.get("fingerprint"), bool(j.get("ready")),
                   bool(j.get("mapped")), j.get("reason"), j)


@dataclass
class RoadmapInfo:
    id: str
    fingerprint: str
    configurations: int
    nonempty_cubes: int
    cube_size: float
    robot: Dict[str, Any]
    bounding_box: Dict[str, Vec3]
    raw: Dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def sections(self) -> List[Section]:
        """The robot's geometry per section, base to tip, from either form of `robot` (legacy: 3 copies)."""
        return robot_sections(self.robot)

    @property
    def discretization(self) -> Dict[str, Any]:
        return dict(self.raw.get("discretization", {}))

    def section_discretization(self) -> List[Dict[str, Any]]:
        """samples_per_actuator, length_min and length_max of each section (a single value is every section's)."""
        return section_discretization(self.discretization, len(self.sections))

    @property
    def samples_per_section(self) -> List[int]:
        """The valid samples of each section: the radices of the configuration ids (robot.config_id)."""
        s = self.raw.get("samples_per_section")
        return list(s) if isinstance(s, list) else [int(s)] * len(self.sections)

    @classmethod
    def from_json(cls, j: dict) -> "RoadmapInfo":
        return cls(j["id"], j.get("fingerprint", ""), int(j["configurations"]), int(j.get("nonempty_cubes", 0)),
                   float(j["cube_size"]), dict(j.get("robot", {})), dict(j.get("bounding_box", {})), j)
