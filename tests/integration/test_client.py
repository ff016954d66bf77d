"""The Python client (clients/python) against a real roadmap-server on loopback: typed answers equal to the
raw API's, errors with the API's code and HTTP status, retries on 503 after Retry-After, timeouts, batch,
`pip install` of the package and its examples; every obstacle kind planned around and checked clear by
dense sampling of the answer's motion with this file's own kinematics; bad obstacle values refused by the
client, named as the server names them."""
import http.server
import json
import math
import os
import shutil
import socket
import subprocess
import sys
import threading
import random
import time
import unittest

import harness as h
import reference_model as ref

CLIENT_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                          "clients", "python")
sys.path.insert(0, os.path.join(CLIENT_DIR, "src"))
import roadmap_client as rc  # noqa: E402


def without_times(answer):
    a = h.without_times(answer)
    a.get("stats", {}).pop("refine_ms", None)
    return a


# ---- independent geometry: the closed-form kinematics of docs/spec.md 1 and each kind's distance ----

def arm_samples(lengths, robot, per_section=24, per_joint=6):
    """Points on the three arcs and the joint segments of the configuration `lengths`, and its tip."""
    return ref.backbone(lengths, robot, per_section, per_joint)


def motion_samples(waypoints, robot, steps=24):
    """Arm points along the answer's motion: the nine lengths linear between waypoints (docs/spec.md 10.1)."""
    for w0, w1 in zip(waypoints, waypoints[1:]):
        for k in range(steps + (w1 is waypoints[-1])):
            u = k / steps
            yield arm_samples([[a + u * (b - a) for a, b in zip(s0, s1)] for s0, s1 in zip(w0.lengths, w1.lengths)],
                              robot)[0]


def _sub(a, b):
    return [x - y for x, y in zip(a, b)]


def _norm(v):
    return math.sqrt(sum(x * x for x in v))


def distance_function(ob):
    """d(p): the distance of point p to obstacle ob (a roadmap_client kind), 0 inside."""
    if isinstance(ob, rc.Sphere):
        return lambda p: max(0.0, _norm(_sub(p, ob.center)) - ob.radius)
    if isinstance(ob, rc.Box):
        w, x, y, z = (v / _norm(ob.rotation) for v in (ob.rotation or (1, 0, 0, 0)))
        rot = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
               [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
               [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]

        def box(p):
            d = _sub(p, ob.center)
            q = [sum(rot[k][i] * d[k] for k in range(3)) for i in range(3)]  # R^T d: into the box frame
            return _norm([max(0.0, abs(q[i]) - ob.half_extents[i]) for i in range(3)])
        return box
    if isinstance(ob, rc.Capsule):
        ab = _sub(ob.b, ob.a)

        def capsule(p):
            t = sum(u * v for u, v in zip(_sub(p, ob.a), ab)) / max(sum(v * v for v in ab), 1e-300)
            t = min(1.0, max(0.0, t))
            return max(0.0, _norm(_sub(p, [a + t * v for a, v in zip(ob.a, ab)])) - ob.radius)
        return capsule
    centre = [sum(q[i] for q in ob.points) / len(ob.points) for i in range(3)]
    extent = max(_norm(_sub(q, centre)) for q in ob.points) + ob.radius

    def cloud(p):
        far = _norm(_sub(p, centre)) - extent  # a lower bound; exact points only where it could matter
        if far > 0.05:
            return far
        return max(0.0, min(_norm(_sub(p, q)) for q in ob.points) - ob.radius)
    return cloud


def smallest_distance(waypoints, robot, ob):
    d = distance_function(ob)
    return min(min(d(p) for p in pts) for pts in motion_samples(waypoints, robot))


def kind_around(kind, c, size):
    if kind == "sphere":
        return rc.Sphere(c, size)
    if kind == "box":
        return rc.Box(c, [size, 0.6 * size, 0.8 * size], rotation=[0.8, 0.2, 0.5, -0.3])  # not unit: normalized
    if kind == "capsule":
        return rc.Capsule([c[0] - size, c[1] + 0.5 * size, c[2]], [c[0] + size, c[1] - 0.5 * size, c[2]], 0.6 * size)
    return rc.Points(h.sphere_cloud(c, size, 150), 0.01)


class ScriptedServer:
    """A loopback HTTP server answering GETs from a list of (status, headers, body); for the retry logic,
    which a real server's 503 cannot exercise deterministically."""

    def __init__(self, script):
        self.script = list(script)
        self.requests = 0
        outer = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def do_GET(self):
                status, headers, body = outer.script[min(outer.requests, len(outer.script) - 1)]
                outer.requests += 1
                data = json.dumps(body).encode()
                self.send_response(status)
                for k, v in headers.items():
                    self.send_header(k, v)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def log_message(self, *args):
                pass

        self.httpd = http.server.HTTPServer(("127.0.0.1", 0), Handler)
        self.url = "http://127.0.0.1:%d" % self.httpd.server_port
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()

    def close(self):
        self.httpd.shutdown()
        self.httpd.server_close()


HEALTH = {"ready": True, "status": "ok", "roadmap": "r1", "in_flight": 0, "uptime_s": 1.0}
OVERLOADED = {"error": {"code": "overloaded", "message": "more than 8 queries in flight; retry later"}}


class ClientTest(h.ServerTestCase):
    SCRATCH = "client"

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.client = rc.RoadmapClient(cls.url, timeout=60)

    def request(self, start, goal_id, **options):
        goal = self.client.fk(rc.ConfigId(goal_id)).tip
        return rc.PlanRequest(rc.ConfigId(start), rc.Point(*goal), options=rc.Options(**options) if options else None)

    def test_goal_directions_reach_and_tip_frames_are_typed(self):
        fk = self.client.fk(rc.ConfigId(self.n // 3))
        self.assertIsInstance(fk.tip_frame, rc.TipFrame)
        goal = rc.DirectedGoal(rc.Point(*fk.tip), [2 * t for t in fk.tip_frame.tangent], 20)
        self.assertEqual(goal.to_json()["tolerance_deg"], 20.0)
        for call in (self.client.plan, self.client.ik):
            req = rc.PlanRequest(rc.ConfigId(self.n // 7), goal)
            answer = call(req)
            status, _, raw = h.request_json(self.server.port, "POST", "/v1/plan" if call == self.client.plan else "/v1/ik",
                                            req.to_json())
            self.assertEqual(without_times(answer.raw), without_times(raw))
            if answer.ok:
                self.assertLessEqual(answer.direction_error_deg, 20)
                self.assertEqual(answer.tip_direction, answer.waypoints[-1].tip_tangent)
        plain = self.client.plan(rc.PlanRequest(rc.ConfigId(self.n // 7), rc.Point(*fk.tip)))
        self.assertIsNone(plain.tip_direction)
        self.assertIsNone(plain.direction_error_deg)
        for bad, field in ((lambda: rc.DirectedGoal(rc.Point(0, 0, 0.3), [0, 0, 0]), "goal.direction"),
                           (lambda: rc.DirectedGoal(rc.Point(0, 0, 0.3), [1, 0]), "goal.direction"),
                           (lambda: rc.DirectedGoal(rc.Point(0, 0, 0.3), [1, float("nan"), 0]), "goal.direction[1]"),
                           (lambda: rc.DirectedGoal(rc.Point(0, 0, 0.3), [1, 0, 0], 0), "goal.tolerance_deg"),
                           (lambda: rc.DirectedGoal(rc.Point(0, 0, 0.3), [1, 0, 0], 200), "goal.tolerance_deg")):
            with self.assertRaises(rc.InvalidRequest) as e:
                bad()
            self.assertIn(field, str(e.exception))
        reach = self.client.reach(rc.Point(*fk.tip), bins=16)
        self.assertIsInstance(reach, rc.ReachAnswer)
        self.assertEqual(len(reach.counts), 16)
        self.assertEqual(sum(reach.counts), reach.configs)
        self.assertGreater(reach.configs, 0)
        with self.assertRaises(rc.InvalidRequest):
            self.client.reach([0, 0, 0.3], bins=0)

    def test_answers_are_typed_and_equal_the_raw_api(self):
        for k, metric in enumerate(["angles", "actuator", "angles"]):
            req = self.request(k * self.n // 5, (k + 2) * self.n // 5, metric=metric)
            answer = self.client.plan(req)
            status, _, raw = h.request_json(self.server.port, "POST", "/v1/plan", req.to_json())
            self.assertEqual(status, 200)
            self.assertEqual(without_times(answer.raw), without_times(raw))
            self.assertEqual(answer.status, raw["status"])
            self.assertEqual(answer.metric, metric)
            self.assertIsInstance(answer.stats, rc.PlanStats)
            self.assertEqual(answer.stats.layers, raw["stats"]["layers"])
            self.assertEqual(answer.time_ms, answer.raw["stats"]["time_ms"])
            if answer.ok:
                self.assertIsInstance(answer.waypoints[0], rc.Waypoint)
                self.assertEqual(answer.waypoints[0].id, k * self.n // 5)
                self.assertEqual(len(answer.waypoints), len(answer.cube_path))
                last = answer.waypoints[-1]
                if last.id is not None:
                    self.assertEqual(self.client.fk(rc.ConfigId(last.id)).tip, last.tip)
                self.assertEqual([len(s) for s in last.lengths], [3] * len(self.client.roadmap().sections))
                self.assertIsInstance(last.arcs[0], rc.Arc)
            ik = self.client.ik(req)
            self.assertIn(ik.status, ("ok", "failed"))
            self.assertGreater(len(ik.waypoints), 0)
            self.assertTrue(all(w.id is None for w in ik.waypoints[1:]))
            self.assertIsNone(ik.stats.layers)
            self.assertEqual(ik.stats.iterations, ik.raw["stats"]["iterations"])

    def test_health_roadmap_fk(self):
        health = self.client.health()
        self.assertTrue(health.ready)
        info = self.client.roadmap()
        self.assertEqual(info.id, health.roadmap)
        self.assertEqual(info.configurations, self.n)
        fk = self.client.fk(rc.ConfigId(7))
        self.assertEqual(fk.id, 7)
        self.assertEqual(len(fk.backbone), 1 + 10 * len(info.sections))
        again = self.client.fk(rc.ConfigLengths([s[:2] for s in fk.lengths]))
        self.assertEqual(again.id, 7)

    def test_the_robots_sections_give_the_servers_kinematics_and_ids(self):
        """Per-section geometry read from the roadmap answer: the client's kinematics equal /v1/fk, and the ids'
        mixed radix over samples_per_section picks the samples of this file's own enumeration (reference_model)."""
        info = self.client.roadmap()
        sections = info.sections
        self.assertEqual(len(sections), len(self.client.fk(rc.ConfigId(0)).lengths))
        samples = [ref.section_samples(dict(vars(s)), d) for s, d in zip(sections, info.section_discretization())]
        self.assertEqual(info.samples_per_section, [len(s) for s in samples])
        worst = 0.0
        for k in range(6):
            config = (2 * k + 1) * self.n // 12
            fk = self.client.fk(rc.ConfigId(config))
            points, tip, tangent = rc.backbone(sections, fk.lengths)
            for mine, theirs in zip(points + [tip, tangent], fk.backbone + [fk.tip, fk.tip_frame.tangent]):
                worst = max(worst, max(abs(a - b) for a, b in zip(mine, theirs)))
            ordinals = rc.config_ordinals(config, info.samples_per_section)
            self.assertEqual([list(s[:2]) for s in fk.lengths], [list(samples[i][o]) for i, o in enumerate(ordinals)])
            self.assertEqual(rc.config_id(ordinals, info.samples_per_section), config)
        self.assertLess(worst, 1e-9)
        traj = self.client.plan(self.request(self.n // 5, 3 * self.n // 5, trajectory=rc.TrajectoryOptions(0.02, 0.05, 0.05)))
        self.assertTrue(traj.ok, traj.status)
        self.assertEqual(traj.trajectory.joint_names, rc.joint_names(len(sections)))
        self.assertEqual({len(p.lengths) for p in traj.trajectory.points}, {3 * len(sections)})

    def assertApiError(self, call, http_status, code, mentions=None):
        with self.assertRaises(rc.ApiError) as ctx:
            call()
        self.assertEqual((ctx.exception.http_status, ctx.exception.code), (http_status, code), ctx.exception)
        if mentions:
            self.assertIn(mentions, ctx.exception.message)
        return ctx.exception

    ARM_RADIUS = 0.01

    def test_plans_with_each_obstacle_kind_keep_clear_of_it(self):
        """Each kind is put on the obstacle-free answer's path (at a middle waypoint's tip: that motion
        collides by this file's own check), planned around, and the new motion is densely sampled clear."""
        robot = self.client.roadmap().robot
        rng = random.Random(2026)
        options = rc.Options(arm_radius=self.ARM_RADIUS, refine="cubes")
        for kind in ("sphere", "box", "capsule", "points"):
            with self.subTest(kind=kind):
                tried = self.plan_around(kind, robot, rng, options)
                self.assertIsNotNone(tried, "no query found whose free path the %s blocks and that has a path" % kind)

    def plan_around(self, kind, robot, rng, options):
        for _ in range(40):
            start, goal = rng.randrange(self.n), rng.randrange(self.n)
            free = self.client.plan(rc.PlanRequest(rc.ConfigId(start), rc.ConfigId(goal), options=options))
            if not free.ok or len(free.waypoints) < 5:
                continue
            for w in free.waypoints:  # this file's kinematics are the server's (else the check means nothing)
                self.assertLess(_norm(_sub(arm_samples(w.lengths, robot)[1], w.tip)), 1e-9)
            ob = kind_around(kind, free.waypoints[len(free.waypoints) // 2].tip, 0.03)
            self.assertLess(smallest_distance(free.waypoints, robot, ob), self.ARM_RADIUS)
            answer = self.client.plan(rc.PlanRequest(rc.ConfigId(start), rc.ConfigId(goal), [ob], options))
            if not answer.ok:
                continue
            clearance = smallest_distance(answer.waypoints, robot, ob) - self.ARM_RADIUS
            self.assertGreaterEqual(clearance, -1e-9,
                                    "%s: the answer's motion comes within %.2e m of it" % (kind, clearance))
            self.assertGreaterEqual(clearance + 1e-5, answer.stats.min_clearance)  # a lower bound is no larger
            return answer
        return None

    BAD_OBSTACLES = [  # (class, its fields, the field named): the same fields go to the server as raw JSON
        (rc.Box, {"center": [0, 0, 0], "half_extents": [0.1, 0.0, 0.1]}, "half_extents[1]"),
        (rc.Box, {"center": [0, 0, 0], "half_extents": [0.1, 0.1]}, "half_extents"),
        (rc.Box, {"center": [0, 0, 0], "half_extents": [0.1, 0.1, 101]}, "half_extents[2]"),
        (rc.Box, {"center": [0, 0, 0], "half_extents": [1, 1, 1], "rotation": [0, 0, 0, 0]}, "rotation"),
        (rc.Box, {"center": [0, 0, 0], "half_extents": [1, 1, 1], "rotation": [1, 0, 0]}, "rotation"),
        (rc.Box, {"center": [0, 0, 0], "half_extents": [1, 1, 1], "rotation": [1, 0, 2e3, 0]}, "rotation[2]"),
        (rc.Box, {"center": [0, 1001, 0], "half_extents": [1, 1, 1]}, "center[1]"),
        (rc.Capsule, {"a": [0, 0, 0], "b": [0, 0, 1], "radius": -1}, "radius"),
        (rc.Capsule, {"a": [0, 0, 0], "b": [0, "1", 1], "radius": 0.1}, "b[1]"),
        (rc.Capsule, {"a": [0, 0], "b": [0, 0, 1], "radius": 0.1}, "a"),
        (rc.Points, {"points": [[0, 0, 0], [0, 0]], "radius": 0.1}, "points[1]"),
        (rc.Points, {"points": [[0, 0, 0]], "radius": 0}, "radius"),
        (rc.Points, {"points": [[0, 0, True]], "radius": 0.1}, "points[0][2]"),
        (rc.Sphere, {"center": [0, 0, 0], "radius": 200}, "radius"),
    ]

    def test_bad_obstacle_values_are_refused_by_the_client_naming_the_field(self):
        good = {"start": {"id": 1}, "goal": {"point": [0.0, 0.0, 0.3]}}
        types = {rc.Box: "box", rc.Capsule: "capsule", rc.Points: "points", rc.Sphere: "sphere"}
        for kind, fields_, field_name in self.BAD_OBSTACLES:
            raw = dict(fields_, type=types[kind])
            with self.subTest(field=field_name, raw=raw):
                with self.assertRaises(rc.InvalidRequest) as ctx:
                    kind(**fields_)
                self.assertEqual((ctx.exception.field, ctx.exception.code), (field_name, "invalid_field"))
                self.assertTrue(str(ctx.exception).startswith(field_name + " must "), str(ctx.exception))
                # The server refuses the same value and names the same field.
                e = self.assertApiError(lambda: self.client.plan(dict(good, obstacles=[raw])), 400, "invalid_field")
                self.assertIn("obstacles[0].%s must" % field_name, e.message)
        for nan in (float("nan"), float("inf")):
            with self.assertRaises(rc.InvalidRequest) as ctx:
                rc.Capsule([0, 0, 0], [0, 0, nan], 0.1)
            self.assertEqual(ctx.exception.field, "b[2]")

    def test_limits_are_checked_before_sending(self):
        stub = ScriptedServer([(200, {}, HEALTH)])
        try:
            client = rc.RoadmapClient(stub.url, max_points=300, max_obstacles=3)
            cloud = rc.Points(h.sphere_cloud([0, 0, 0.3], 0.05, 200), 0.01)
            untyped = rc.Obstacle(cloud.to_json())  # counted too
            req = rc.PlanRequest(rc.ConfigId(1), rc.Point(0, 0, 0.3), [rc.Sphere([1, 1, 1], 0.1), cloud, untyped])
            with self.assertRaises(rc.InvalidRequest) as ctx:
                client.plan(req)
            self.assertEqual((ctx.exception.field, ctx.exception.code), ("obstacles[2].points", "too_many_points"))
            self.assertIn("at most 300", str(ctx.exception))
            with self.assertRaises(rc.InvalidRequest) as ctx:
                crowded = rc.PlanRequest(rc.ConfigId(1), rc.Point(0, 0, 0.3), [cloud] * 4)
                client.plan_batch([self.request(1, 2), crowded])
            self.assertEqual((ctx.exception.field, ctx.exception.code), ("queries[1].obstacles", "too_many_obstacles"))
            self.assertEqual(stub.requests, 0)  # nothing was sent
        finally:
            stub.close()
        with self.assertRaises(rc.InvalidRequest) as ctx:
            rc.Points([[0, 0, 0]] * (rc.MAX_POINTS + 1), 0.01)
        self.assertEqual((ctx.exception.field, ctx.exception.code), ("points", "too_many_points"))

    def test_values_at_the_limits_are_accepted_by_client_and_server(self):
        edge = [rc.Sphere([1000, -1000, 1000], 100), rc.Box([0, 0, -1000], [100, 1e-6, 100], [1e3, 0, 0, 0]),
                rc.Box([0, 0, -600], [1, 1, 1], [0, 0, 1e-6, 0]), rc.Capsule([5, 5, 5], [5, 5, 5], 0.5),
                rc.Points([], 0.01), rc.Points([[-1000, 1000, 0]], 100)]
        answer = self.client.plan(rc.PlanRequest(rc.ConfigId(3), rc.ConfigId(self.n // 2), edge))
        self.assertIn(answer.status, ("ok", "no_path"))
        self.assertEqual(answer.raw["stats"].get("min_clearance") is None, not answer.ok)

    def test_errors_carry_the_api_code_and_http_status(self):
        c = self.client
        self.assertApiError(lambda: c.fk(rc.ConfigId(self.n)), 422, "unknown_configuration")
        self.assertApiError(lambda: c.plan({"start": {"id": 1}, "goal": {"point": [0.1, 0.2]}}), 400, "invalid_field",
                            "goal.point")
        self.assertApiError(lambda: c.plan(self.request(1, 2, metric="bogus")), 400, "invalid_field", "metric")
        self.assertApiError(lambda: c.plan({"start": {"id": 1}}), 400, "missing_field", "goal")
        self.assertApiError(lambda: c.ik(rc.PlanRequest(rc.Point(0.0, 0.0, 0.4), rc.Point(0.1, 0.0, 0.3))), 422,
                            "start_configuration_required")
        self.assertEqual(c.health().in_flight, 0)  # the server is fine after each

    def test_retries_503_after_retry_after(self):
        waits = []
        stub = ScriptedServer([(503, {"Retry-After": "2"}, OVERLOADED)] * 2 + [(200, {}, HEALTH)])
        try:
            health = rc.RoadmapClient(stub.url, retries=3, sleep=waits.append).health()
        finally:
            stub.close()
        self.assertEqual(health.roadmap, "r1")
        self.assertEqual(waits, [2.0, 2.0])
        self.assertEqual(stub.requests, 3)

    def test_gives_up_after_retries_and_on_long_retry_after(self):
        waits = []
        stub = ScriptedServer([(503, {"Retry-After": "1"}, OVERLOADED)])
        try:
            e = self.assertApiError(lambda: rc.RoadmapClient(stub.url, retries=2, sleep=waits.append).health(),
                                    503, "overloaded")
            self.assertEqual(e.retry_after, 1.0)
            self.assertEqual((waits, stub.requests), ([1.0, 1.0], 3))
            stub.requests, waits[:] = 0, []
            stub.script = [(503, {"Retry-After": "30"}, OVERLOADED)]
            self.assertApiError(lambda: rc.RoadmapClient(stub.url, max_retry_wait=10, sleep=waits.append).health(),
                                503, "overloaded")
            self.assertEqual((waits, stub.requests), ([], 1))
            stub.script = [(503, {"Retry-After": "Wed, 21 Oct 2015 07:28:00 GMT"}, OVERLOADED), (200, {}, HEALTH)]
            stub.requests = 0
            rc.RoadmapClient(stub.url, sleep=waits.append).health()
            self.assertEqual(waits, [0.0])  # a date in the past: retry at once
        finally:
            stub.close()

    def test_transport_errors_and_timeouts(self):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]  # closed again below: nothing listens there
        with self.assertRaises(rc.TransportError):
            rc.RoadmapClient("http://127.0.0.1:%d" % port, timeout=5).health()
        silent = socket.socket()
        silent.bind(("127.0.0.1", 0))
        silent.listen(1)  # accepts connections, never answers
        try:
            t0 = time.monotonic()
            with self.assertRaises(rc.TransportError):
                rc.RoadmapClient("http://127.0.0.1:%d" % silent.getsockname()[1], timeout=0.5).health()
            self.assertLess(time.monotonic() - t0, 5.0)
        finally:
            silent.close()

    def test_batch_answers_in_order_with_errors_in_place(self):
        queries = [self.request(k * self.n // 7, (k + 3) * self.n // 7) for k in range(3)]
        queries.insert(1, rc.PlanRequest(rc.ConfigId(self.n), rc.Point(0.0, 0.0, 0.3)))
        results = self.client.plan_batch(queries, options=rc.Options(metric="actuator"))
        self.assertEqual(len(results), 4)
        self.assertIsInstance(results[1], rc.ApiError)
        self.assertEqual(results[1].code, "unknown_configuration")
        for q, r in zip(queries[0:1] + queries[2:], results[0:1] + results[2:]):
            single = rc.PlanRequest(q.start, q.goal, options=rc.Options(metric="actuator"))
            self.assertEqual(without_times(r.raw), without_times(self.client.plan(single).raw))


class InstalledClientTest(h.ServerTestCase):
    """pip installs the package offline into a fresh venv; its examples run against a real server."""

    SCRATCH = "client-pip"

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        venv = os.path.join(cls.dir, "venv")
        subprocess.run(["/usr/bin/python3", "-m", "venv", "--without-pip", "--system-site-packages", venv], check=True)
        cls.python = os.path.join(venv, "bin", "python")
        src = os.path.join(cls.dir, "src")  # a copy: setuptools writes build/ and egg-info next to the sources
        shutil.copytree(CLIENT_DIR, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
        cls.pip = subprocess.run([cls.python, "-m", "pip", "install", "--no-build-isolation", "--no-index", src],
                                 capture_output=True, text=True)

    def run_example(self, name, *args):
        env = dict(os.environ)
        env.pop("PYTHONPATH", None)  # the installed package, not the source tree
        return subprocess.run([self.python, os.path.join(CLIENT_DIR, "examples", name), "--url", self.url] + list(args),
                              capture_output=True, text=True, env=env, cwd=self.dir, timeout=300)

    def test_pip_installs_the_package(self):
        self.assertEqual(self.pip.returncode, 0, self.pip.stdout + self.pip.stderr)
        out = subprocess.run([self.python, "-c", "import roadmap_client; print(roadmap_client.__file__)"],
                             capture_output=True, text=True, cwd=self.dir, env={"PATH": os.environ["PATH"]})
        self.assertTrue(out.stdout.startswith(os.path.join(self.dir, "venv")), out.stdout + out.stderr)

    def test_plan_once_example(self):
        out = self.run_example("plan_once.py")
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        self.assertRegex(out.stdout, r"roadmap\s+status ok\s+cost \d+\.\d+")
        self.assertRegex(out.stdout, r"IK\s+status (ok|failed)")

    def test_batch_example(self):
        out = self.run_example("batch_plans.py", "--count", "3")
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        self.assertEqual(len(out.stdout.strip().splitlines()), 4, out.stdout)
        self.assertIn("query 3: error unknown_configuration", out.stdout)

    def test_trajectory_example(self):
        out = self.run_example("trajectory_csv.py", "--dt", "0.05")
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        rows = out.stdout.strip().splitlines()
        self.assertEqual(rows[0].split(",")[1:], ["s%d.l%d" % (i, j) for i in (1, 2, 3) for j in (1, 2, 3)])
        times = [float(r.split(",")[0]) for r in rows[1:]]
        self.assertEqual(times[0], 0.0)
        self.assertTrue(all(b > a for a, b in zip(times, times[1:])))
        # It starts at the start configuration (the example's: a quarter into the ids).
        n = rc.RoadmapClient(self.url).roadmap().configurations
        start = [x for s in rc.RoadmapClient(self.url).fk(rc.ConfigId(n // 4)).lengths for x in s]
        first = [float(x) for x in rows[1].split(",")[1:]]
        self.assertLess(max(abs(a - b) for a, b in zip(first, start)), 1e-6)


if __name__ == "__main__":
    unittest.main()
