"""The HTTP client. Standard library only (urllib); one instance may be shared by threads."""
import array
import copy
import email.utils
import json
import re
import socket
import sys
import time
import urllib.error
import urllib.request
from typing import Any, Callable, List, Mapping, Optional, Sequence, Union

from .errors import ApiError, InvalidRequest, TransportError
from .models import Config, FkAnswer, Health, Options, PlanAnswer, PlanRequest, Point, ReachAnswer, RoadmapInfo, RobotInfo, SceneInfo
from .obstacles import MAX_OBSTACLES, MAX_POINTS, check_obstacles

RequestLike = Union[PlanRequest, Mapping[str, Any]]

ROBOT_NAME = re.compile(r"[a-z0-9][a-z0-9_-]{0,63}\Z")
SCENE_NAME = re.compile(r"[a-z0-9][a-z0-9_-]{0,63}\Z")
TOKEN = re.compile(r"[A-Za-z0-9._~+/=-]{1,512}\Z")


class RoadmapClient:
    """A client of roadmap-server's API v1.

    timeout: seconds for connecting and for each read of one HTTP exchange (a socket timeout).
    retries: how often a 503 (overloaded, not_ready) is retried, after waiting its Retry-After
             (default 1 s if absent). A Retry-After longer than max_retry_wait is not waited for: the
             503 is raised at once as ApiError.
    max_obstacles, max_points: the server's --max-obstacles and --max-points (its defaults here); a
             PlanRequest beyond them raises InvalidRequest before it is sent. None: not checked here.
    robot:   the robot of the store every call asks for (its routes /v1/robots/NAME/...); None: the store's
             default robot (the unprefixed routes). Each endpoint method also takes robot= for one call.
    token:   a bearer token of a server with access control (docs/http.md, "Access control"), sent as
             Authorization: Bearer TOKEN on every call; None: no header. A missing or malformed token raises
             ApiError code "unauthorized" (HTTP 401), a token the server does not hold or without the scope
             "forbidden" (403). The token is never part of an error message or of repr().
    """

    def __init__(self, base_url: str = "http://127.0.0.1:8080", timeout: float = 30.0, retries: int = 3,
                 max_retry_wait: float = 10.0, sleep: Callable[[float], None] = time.sleep,
                 max_obstacles: Optional[int] = MAX_OBSTACLES, max_points: Optional[int] = MAX_POINTS,
                 robot: Optional[str] = None, token: Optional[str] = None):
        self.base_url = base_url.rstrip("/")
        self._token = _checked_token(token)
        self.robot = _checked_robot(robot)
        self.timeout = timeout
        self.retries = retries
        self.max_retry_wait = max_retry_wait
        self._sleep = sleep
        self.max_obstacles = max_obstacles
        self.max_points = max_points

    def for_robot(self, robot: Optional[str]) -> "RoadmapClient":
        """A client like this one whose calls ask for `robot` (None: the default robot)."""
        other = copy.copy(self)
        other.robot = _checked_robot(robot)
        return other

    # ---- endpoints ----

    def robots(self) -> List[RobotInfo]:
        """GET /v1/robots (docs/spec.md 12.3): every robot of the store, sorted by name."""
        return [RobotInfo.from_json(r) for r in self._call("GET", "/v1/robots").get("robots", [])]

    def health(self, robot: Optional[str] = None) -> Health:
        return Health.from_json(self._call("GET", self._path(robot, "/health")))

    def roadmap(self, robot: Optional[str] = None) -> RoadmapInfo:
        return RoadmapInfo.from_json(self._call("GET", self._path(robot, "/roadmap")))

    def fk(self, config: Config, robot: Optional[str] = None) -> FkAnswer:
        return FkAnswer.from_json(self._call("POST", self._path(robot, "/fk"), {"config": config.to_json()}))

    def reach(self, point: Union[Point, Sequence[float]], bins: Optional[int] = None,
              robot: Optional[str] = None) -> ReachAnswer:
        """POST /v1/reach: the tip directions of the configurations of the point's cube (bins: 1 to 2048)."""
        body: dict = {"point": point.to_json()["point"] if isinstance(point, Point) else [float(v) for v in point]}
        if bins is not None:
            if isinstance(bins, bool) or not isinstance(bins, int) or not 1 <= bins <= 2048:
                raise InvalidRequest("bins", "must be an integer in [1, 2048], got %r" % (bins,))
            body["bins"] = bins
        return ReachAnswer.from_json(self._call("POST", self._path(robot, "/reach"), body))

    def plan(self, request: RequestLike, robot: Optional[str] = None) -> PlanAnswer:
        return PlanAnswer.from_json(self._call("POST", self._path(robot, "/plan"), self._request_json(request)))

    def ik(self, request: RequestLike, robot: Optional[str] = None) -> PlanAnswer:
        return PlanAnswer.from_json(self._call("POST", self._path(robot, "/ik"), self._request_json(request)))

    def plan_batch(self, queries: Sequence[RequestLike], options: Optional[Options] = None,
                   robot: Optional[str] = None) -> List[Union[PlanAnswer, ApiError]]:
        """POST /v1/plan/batch (docs/spec.md 10.5): one result per query, in order; a query the server refused is
        an ApiError in its place (http_status 0: it has no HTTP status of its own), never raised."""
        body: dict = {"queries": [self._request_json(q, "queries[%d]." % i) for i, q in enumerate(queries)]}
        if options is not None:
            body["options"] = options.to_json()
        answer = self._call("POST", self._path(robot, "/plan/batch"), body)
        results = answer.get("results")
        if not isinstance(results, list) or len(results) != len(queries):
            raise TransportError("batch answer without one result per query")
        return [ApiError.from_body(r, 0) if "error" in r else PlanAnswer.from_json(r) for r in results]

    # ---- scenes (docs/spec.md 12.2): obstacles uploaded once, named by plans with PlanRequest(scene=NAME) ----

    def put_scene(self, name: str, obstacles: Sequence[Any], robot: Optional[str] = None) -> SceneInfo:
        """Uploads (or replaces) scene `name`; the server prepares it once. Answers its version and size."""
        check_obstacles(obstacles, None, None)
        body = {"obstacles": [o.to_json() if hasattr(o, "to_json") else dict(o) for o in obstacles]}
        return SceneInfo.from_json(self._call("PUT", self._path(robot, "/scenes/" + _checked_scene(name)), body))

    def put_depth_scene(self, name: str, depth: Any, intrinsics: Mapping[str, float], pose: Mapping[str, Any],
                        depth_scale: float = 0.001, radius: Optional[float] = None, voxel_size: Optional[float] = None,
                        min_depth: Optional[float] = None, max_depth: Optional[float] = None,
                        stride: Optional[int] = None, robot: Optional[str] = None) -> SceneInfo:
        """Uploads a depth camera's frame as scene `name`: the cloud it projects to (docs/http.md, "Scenes from
        sensors"), a ball of `radius` around each point. Sent raw, its metadata in the Scene-Source header.

        depth: a 2-D NumPy array (unsigned integers: units of depth_scale metres; floats: metres), or without
               NumPy bytes (little-endian uint16), array('H') (uint16), array('f') (float32 metres), or a list
               of rows (ints: uint16, floats: metres). Flat data takes width and height from `intrinsics`.
        intrinsics: fx, fy, cx, cy in pixels (and width, height for flat data).
        pose: the camera's pose in the arm's base frame, {"position": [x, y, z], "orientation": [w, x, y, z]}.
        """
        data, encoding, width, height = _depth_bytes(depth, intrinsics)
        source = {"width": width, "height": height, "encoding": encoding,
                  "pose": {"position": list(pose["position"]), "orientation": list(pose["orientation"])}}
        for key in ("fx", "fy", "cx", "cy"):
            if key not in intrinsics:
                raise InvalidRequest("intrinsics." + key, "is required", "missing_field")
            source[key] = float(intrinsics[key])
        if encoding == "uint16":
            source["depth_scale"] = depth_scale
        for key, value in (("min_depth", min_depth), ("max_depth", max_depth), ("stride", stride)):
            if value is not None:
                source[key] = value
        return self._put_sensor(name, "depth_image", source, data, radius, voxel_size, robot)

    def put_pcd_scene(self, name: str, path: str, pose: Mapping[str, Any], radius: Optional[float] = None,
                      voxel_size: Optional[float] = None, robot: Optional[str] = None) -> SceneInfo:
        """Uploads a PCD file (PCL's format: ascii, binary or binary_compressed) as scene `name`, its points
        mapped by `pose` (the sensor's in the arm's base frame) into balls of `radius`. Sent raw."""
        with open(path, "rb") as f:
            data = f.read()
        source = {"pose": {"position": list(pose["position"]), "orientation": list(pose["orientation"])}}
        return self._put_sensor(name, "pcd", source, data, radius, voxel_size, robot)

    def _put_sensor(self, name, kind, source, data, radius, voxel_size, robot):
        if radius is None:
            raise InvalidRequest("radius", "is required: the ball around every point, metres", "missing_field")
        meta = {kind: source, "radius": radius}
        if voxel_size is not None:
            meta["voxel_size"] = voxel_size
        headers = {"Content-Type": "application/octet-stream", "Scene-Source": json.dumps(meta, separators=(",", ":"))}
        path = self._path(robot, "/scenes/" + _checked_scene(name))
        return SceneInfo.from_json(self._call("PUT", path, raw=(bytes(data), headers)))

    def scene_points(self, name: str, max_points: int = 10000, robot: Optional[str] = None) -> List[List[float]]:
        """At most max_points of the scene's cloud points, evenly chosen (GET /v1/scenes/NAME?points=N)."""
        path = self._path(robot, "/scenes/%s?points=%d" % (_checked_scene(name), int(max_points)))
        return self._call("GET", path).get("sample", [])

    def scenes(self, robot: Optional[str] = None) -> List[SceneInfo]:
        return [SceneInfo.from_json(s) for s in self._call("GET", self._path(robot, "/scenes")).get("scenes", [])]

    def scene(self, name: str, robot: Optional[str] = None) -> SceneInfo:
        return SceneInfo.from_json(self._call("GET", self._path(robot, "/scenes/" + _checked_scene(name))))

    def delete_scene(self, name: str, robot: Optional[str] = None) -> None:
        self._call("DELETE", self._path(robot, "/scenes/" + _checked_scene(name)))

    def _path(self, robot: Optional[str], endpoint: str) -> str:
        """/v1/robots/NAME + endpoint for the call's robot (else the client's), /v1 + endpoint for neither."""
        name = _checked_robot(robot) if robot is not None else self.robot
        return "/v1" + endpoint if name is None else "/v1/robots/%s%s" % (name, endpoint)

    def _request_json(self, request: RequestLike, where: str = "") -> dict:
        if not isinstance(request, PlanRequest):
            return dict(request)
        try:
            check_obstacles(request.obstacles, self.max_obstacles, self.max_points)
        except InvalidRequest as e:
            raise InvalidRequest(where + e.field, e.detail, e.code) from None
        return request.to_json()

    # ---- transport ----

    def _call(self, method: str, path: str, body: Optional[dict] = None, raw=None) -> dict:
        attempt = 0
        while True:
            try:
                return self._exchange(method, path, body, raw)
            except ApiError as e:
                if e.http_status != 503 or attempt >= self.retries:
                    raise
                wait = 1.0 if e.retry_after is None else e.retry_after
                if wait > self.max_retry_wait:
                    raise
                attempt += 1
                self._sleep(wait)

    def _exchange(self, method: str, path: str, body: Optional[dict], raw=None) -> dict:
        # raw: (bytes, headers) sent as they are instead of a JSON body
        data = raw[0] if raw else None if body is None else json.dumps(body).encode("utf-8")
        req = urllib.request.Request(self.base_url + path, data=data, method=method)
        req.add_header("Accept", "application/json")
        if self._token is not None:
            req.add_header("Authorization", "Bearer " + self._token)
        if raw:
            for key, value in raw[1].items():
                req.add_header(key, value)
        elif data is not None:
            req.add_header("Content-Type", "application/json")
        try:
            with urllib.request.urlopen(req, timeout=self.timeout) as res:
                return _parse(res.read(), res.status)
        except urllib.error.HTTPError as e:
            with e:
                payload = e.read()
            try:
                parsed = json.loads(payload) if payload else {}
            except ValueError:
                parsed = {}
            raise ApiError.from_body(parsed, e.code, _retry_after(e.headers.get("Retry-After"))) from None
        except (urllib.error.URLError, socket.timeout, ConnectionError, OSError) as e:
            reason = getattr(e, "reason", e)
            raise TransportError("%s %s%s: %s" % (method, self.base_url, path, reason)) from e


def _depth_bytes(depth, intrinsics):
    """(little-endian bytes, "uint16" or "float32", width, height) of a depth frame."""
    if hasattr(depth, "dtype") and hasattr(depth, "shape"):  # a NumPy array, without importing NumPy
        if len(depth.shape) != 2:
            raise InvalidRequest("depth", "must be a 2-D array (rows of pixels)")
        height, width = depth.shape
        if depth.dtype.kind == "u":
            return depth.astype("<u2").tobytes(), "uint16", int(width), int(height)
        if depth.dtype.kind == "f":
            return depth.astype("<f4").tobytes(), "float32", int(width), int(height)
        raise InvalidRequest("depth", "must hold unsigned integers (units of depth_scale) or floats (metres)")
    if isinstance(depth, list) and depth and isinstance(depth[0], (list, tuple)):
        height, width = len(depth), len(depth[0])
        if any(len(row) != width for row in depth):
            raise InvalidRequest("depth", "rows must all have the same length")
        flat = [v for row in depth for v in row]
        floats = any(isinstance(v, float) for v in flat)
        values = array.array("f" if floats else "H", flat)
    else:
        width, height = intrinsics.get("width"), intrinsics.get("height")
        if not (isinstance(width, int) and isinstance(height, int)):
            raise InvalidRequest("intrinsics.width", "width and height are required for flat depth data", "missing_field")
        if isinstance(depth, array.array):
            if depth.typecode not in ("H", "f"):
                raise InvalidRequest("depth", "an array must be array('H') (uint16) or array('f') (float32 metres)")
            values = depth
        elif isinstance(depth, (bytes, bytearray, memoryview)):
            return bytes(depth), "uint16", width, height
        else:
            flat = list(depth)
            values = array.array("f" if any(isinstance(v, float) for v in flat) else "H", flat)
    if values.itemsize != (4 if values.typecode == "f" else 2):
        raise InvalidRequest("depth", "this platform's array items are not 16-bit integers and 32-bit floats")
    if sys.byteorder == "big":
        values = array.array(values.typecode, values)
        values.byteswap()
    return values.tobytes(), "float32" if values.typecode == "f" else "uint16", width, height


def _checked_scene(name: str) -> str:
    if not (isinstance(name, str) and SCENE_NAME.match(name)):
        raise InvalidRequest("scene", "must be 1 to 64 of a-z, 0-9, _ and -, starting with a letter or digit",
                             "invalid_scene_name")
    return name


def _checked_token(token: Optional[str]) -> Optional[str]:
    if token is not None and not (isinstance(token, str) and TOKEN.match(token)):
        raise InvalidRequest("token", "must be 1 to 512 of A-Z, a-z, 0-9 and - . _ ~ + / =")
    return token


def _checked_robot(robot: Optional[str]) -> Optional[str]:
    if robot is not None and not (isinstance(robot, str) and ROBOT_NAME.match(robot)):
        raise InvalidRequest("robot", "must be 1 to 64 of a-z, 0-9, _ and -, the first a letter or digit")
    return robot


def _parse(payload: bytes, status: int) -> dict:
    try:
        return json.loads(payload)
    except ValueError as e:
        raise TransportError("HTTP %d answer is not JSON" % status) from e


def _retry_after(value: Optional[str]) -> Optional[float]:
    """Retry-After as seconds: delta-seconds or an HTTP date (RFC 9110, 10.2.3)."""
    if not value:
        return None
    value = value.strip()
    if value.isdigit():
        return float(value)
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    return max(0.0, when.timestamp() - time.time())
