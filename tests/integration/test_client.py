"""The Python client (clients/python) against a real roadmap-server on loopback: typed answers equal to the
raw API's, errors with the API's code and HTTP status, retries on 503 after Retry-After, timeouts, batch,
`pip install` of the package and its examples."""
import http.server
import json
import os
import shutil
import socket
import subprocess
import sys
import threading
import time
import unittest

import harness as h

CLIENT_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                          "clients", "python")
sys.path.insert(0, os.path.join(CLIENT_DIR, "src"))
import roadmap_client as rc  # noqa: E402


def without_times(answer):
    a = h.without_times(answer)
    a.get("stats", {}).pop("refine_ms", None)
    return a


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


class ClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.store = h.fresh_dir("client")
        cls.summary = h.build_roadmap(cls.store)
        cls.server = h.Server(cls.store)
        cls.url = "http://127.0.0.1:%d" % cls.server.port
        cls.client = rc.RoadmapClient(cls.url, timeout=60)
        cls.n = cls.summary["configurations"]

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def request(self, start, goal_id, **options):
        goal = self.client.fk(rc.ConfigId(goal_id)).tip
        return rc.PlanRequest(rc.ConfigId(start), rc.Point(*goal), options=rc.Options(**options) if options else None)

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
                self.assertEqual([len(s) for s in last.lengths], [3, 3, 3])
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
        self.assertEqual(len(fk.backbone), 31)
        again = self.client.fk(rc.ConfigLengths([s[:2] for s in fk.lengths]))
        self.assertEqual(again.id, 7)

    def assertApiError(self, call, http_status, code, mentions=None):
        with self.assertRaises(rc.ApiError) as ctx:
            call()
        self.assertEqual((ctx.exception.http_status, ctx.exception.code), (http_status, code), ctx.exception)
        if mentions:
            self.assertIn(mentions, ctx.exception.message)
        return ctx.exception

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
        try:
            results = self.client.plan_batch(queries, options=rc.Options(metric="actuator"))
        except rc.ApiError as e:
            if e.code == "not_found":
                self.skipTest("this server has no POST /v1/plan/batch")
            raise
        self.assertEqual(len(results), 4)
        self.assertIsInstance(results[1], rc.ApiError)
        self.assertEqual(results[1].code, "unknown_configuration")
        for q, r in zip(queries[0:1] + queries[2:], results[0:1] + results[2:]):
            single = rc.PlanRequest(q.start, q.goal, options=rc.Options(metric="actuator"))
            self.assertEqual(without_times(r.raw), without_times(self.client.plan(single).raw))


class InstalledClientTest(unittest.TestCase):
    """pip installs the package offline into a fresh venv; its examples run against a real server."""

    @classmethod
    def setUpClass(cls):
        cls.dir = h.fresh_dir("client-pip")
        cls.store = os.path.join(cls.dir, "store")
        h.build_roadmap(cls.store)
        cls.server = h.Server(cls.store)
        cls.url = "http://127.0.0.1:%d" % cls.server.port
        venv = os.path.join(cls.dir, "venv")
        subprocess.run(["/usr/bin/python3", "-m", "venv", "--without-pip", "--system-site-packages", venv], check=True)
        cls.python = os.path.join(venv, "bin", "python")
        src = os.path.join(cls.dir, "src")  # a copy: setuptools writes build/ and egg-info next to the sources
        shutil.copytree(CLIENT_DIR, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
        cls.pip = subprocess.run([cls.python, "-m", "pip", "install", "--no-build-isolation", "--no-index", src],
                                 capture_output=True, text=True)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def run_example(self, name, *args):
        env = dict(os.environ)
        env.pop("PYTHONPATH", None)  # the installed package, not the source tree
        return subprocess.run([self.python, os.path.join(CLIENT_DIR, "examples", name), "--url", self.url] + list(args),
                              capture_output=True, text=True, env=env, cwd=self.dir, timeout=300)

    def server_knows(self, option):
        req = {"start": {"id": 0}, "goal": {"point": [0.0, 0.0, 0.4]}, "options": option}
        status, _, body = h.request_json(self.server.port, "POST", "/v1/plan", req)
        return not (status == 400 and body["error"]["code"] == "unknown_field")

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
        status, _, _ = h.request(self.server.port, "POST", "/v1/plan/batch", {"queries": []})
        if status == 404:
            self.skipTest("this server has no POST /v1/plan/batch")
        out = self.run_example("batch_plans.py", "--count", "3")
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        self.assertEqual(len(out.stdout.strip().splitlines()), 4, out.stdout)
        self.assertIn("query 3: error unknown_configuration", out.stdout)

    def test_trajectory_example(self):
        if not self.server_knows({"trajectory": {"max_velocity": 0.02, "max_acceleration": 0.05, "dt": 0.02}}):
            self.skipTest("this server has no trajectory option")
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
