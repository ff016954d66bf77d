"""The HTTP client. Standard library only (urllib); one instance may be shared by threads."""
import copy
import email.utils
import json
import re
import socket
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

    def _call(self, method: str, path: str, body: Optional[dict] = None) -> dict:
        attempt = 0
        while True:
            try:
                return self._exchange(method, path, body)
            except ApiError as e:
                if e.http_status != 503 or attempt >= self.retries:
                    raise
                wait = 1.0 if e.retry_after is None else e.retry_after
                if wait > self.max_retry_wait:
                    raise
                attempt += 1
                self._sleep(wait)

    def _exchange(self, method: str, path: str, body: Optional[dict]) -> dict:
        data = None if body is None else json.dumps(body).encode("utf-8")
        req = urllib.request.Request(self.base_url + path, data=data, method=method)
        req.add_header("Accept", "application/json")
        if self._token is not None:
            req.add_header("Authorization", "Bearer " + self._token)
        if data is not None:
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
