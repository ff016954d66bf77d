"""roadmap-server over real HTTP on loopback, against a small roadmap built at test time."""
import json
import re
import random
import signal
import threading
import time
import unittest


import harness as h


validate = h.validate


class ServerTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.store = h.fresh_dir("server")
        cls.summary = h.build_roadmap(cls.store)
        cls.server = h.Server(cls.store, "--max-obstacles", "64", "--max-in-flight", "64")
        cls.port = cls.server.port
        cls.n = cls.summary["configurations"]
        rng = random.Random(5)
        cls.requests = []
        for i in range(12):
            req = {"start": {"id": rng.randrange(cls.n)}, "goal": {"config": None}}
            req["goal"] = {"id": rng.randrange(cls.n)}
            if i % 3 == 1:
                _, fk = h.query_cli(cls.store, "fk", {"config": {"id": rng.randrange(cls.n)}})
                req["obstacles"] = [{"type": "sphere", "center": fk["tip"], "radius": 0.06}]
            if i % 4 == 2:
                req["options"] = {"metric": "actuator"}
            cls.requests.append(req)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def plan(self, body, **kw):
        return h.request_json(self.port, "POST", "/v1/plan", body, **kw)

    def assertError(self, response, status, code):
        got_status, headers, body = response
        self.assertEqual(got_status, status, body)
        validate(body, "error_response.json")
        self.assertEqual(body["error"]["code"], code, body)
        # The server keeps serving after every bad input.
        self.assertEqual(h.request(self.port, "GET", "/v1/health")[0], 200)
        return body["error"]["message"]

    def test_every_endpoint_answers_to_its_schema(self):
        status, _, health = h.request_json(self.port, "GET", "/v1/health")
        self.assertEqual(status, 200)
        validate(health, "health_response.json")
        self.assertTrue(health["ready"])
        status, _, info = h.request_json(self.port, "GET", "/v1/roadmap")
        validate(info, "roadmap_response.json")
        self.assertEqual(info["id"], self.summary["id"])
        self.assertEqual(info["nonempty_cubes"], self.summary["nonempty_cubes"])
        self.assertEqual(info["id"], health["roadmap"])
        for cfg in [{"id": 17}, {"lengths": [[0.01, -0.005], [0.0, 0.002], [-0.02, 0.01]]}]:
            validate({"config": cfg}, "fk_request.json")
            status, _, fk = h.request_json(self.port, "POST", "/v1/fk", {"config": cfg})
            self.assertEqual(status, 200, fk)
            validate(fk, "fk_response.json")
            for sec in fk["lengths"]:
                self.assertAlmostEqual(sec[0] + sec[1] + sec[2], 0.0, places=15)  # l3 = -(l1 + l2)
        seen = set()
        for req in self.requests + [{"start": {"id": 3}, "goal": {"point": [2.0, 0, 0]}}]:
            validate(req, "plan_request.json")
            status, _, ans = self.plan(req)
            self.assertEqual(status, 200, ans)
            validate(ans, "plan_response.json")
            seen.add(ans["status"])
            status, _, ik = h.request_json(self.port, "POST", "/v1/ik", req)
            self.assertEqual(status, 200, ik)
            validate(ik, "ik_response.json")
        self.assertEqual(seen, {"ok", "no_path"})
        status, headers, metrics = h.request(self.port, "GET", "/metrics")
        self.assertEqual(status, 200)
        text = metrics.decode()
        self.assertIn('roadmap_requests_total{route="/v1/plan",status="200"}', text)
        self.assertIn("roadmap_request_duration_seconds_bucket", text)
        self.assertIn("roadmap_queries_in_flight", text)
        self.assertIn('roadmap_info{roadmap="%s"} 1' % self.summary["id"], text)

    def test_goal_directions_and_reach(self):
        status, _, fk = h.request_json(self.port, "POST", "/v1/fk", {"config": {"id": 1200}})
        frame = fk["tip_frame"]
        for a, b in (("tangent", "normal"), ("normal", "binormal"), ("tangent", "binormal")):
            self.assertAlmostEqual(sum(x * y for x, y in zip(frame[a], frame[b])), 0.0, places=12)
        tangent = frame["tangent"]
        for goal in ({"point": fk["tip"], "direction": [3 * t for t in tangent], "tolerance_deg": 5},
                     {"id": 1200, "direction": tangent},
                     {"point": fk["tip"], "direction": [-t for t in tangent], "tolerance_deg": 1}):
            for refine in ("none", "cubes", "free"):
                req = {"start": {"id": 3}, "goal": goal, "options": {"refine": refine}}
                validate(req, "plan_request.json")
                status, _, ans = self.plan(req)
                self.assertEqual(status, 200, ans)
                validate(ans, "plan_response.json")
                if ans["status"] == "ok":
                    tol = goal.get("tolerance_deg", 10)
                    self.assertLessEqual(ans["direction_error_deg"], tol)
                    self.assertEqual(ans["tip_direction"], ans["waypoints"][-1]["tip_tangent"])
                else:
                    self.assertEqual(ans["reason"], "direction_unreachable", ans)
            status, _, ik = h.request_json(self.port, "POST", "/v1/ik", {"start": {"id": 3}, "goal": goal})
            self.assertEqual(status, 200, ik)
            validate(ik, "ik_response.json")
            if ik["status"] == "ok":
                self.assertLessEqual(ik["direction_error_deg"], goal.get("tolerance_deg", 10))
        # Without a direction, no new field.
        status, _, plain = self.plan({"start": {"id": 3}, "goal": {"id": 1200}})
        self.assertNotIn("tip_direction", plain)
        self.assertNotIn("tip_tangent", plain["waypoints"][-1])
        for bad, field in (({"point": fk["tip"], "direction": [0, 0, 0]}, "goal.direction"),
                           ({"point": fk["tip"], "direction": [1, 0]}, "goal.direction"),
                           ({"point": fk["tip"], "direction": [1, 0, 0], "tolerance_deg": 181}, "goal.tolerance_deg"),
                           ({"point": fk["tip"], "tolerance_deg": 10}, "goal.tolerance_deg")):
            status, _, err = self.plan({"start": {"id": 3}, "goal": bad})
            self.assertEqual(status, 400, err)
            self.assertIn(field, err["error"]["message"])
        req = {"point": fk["tip"], "bins": 20}
        validate(req, "reach_request.json")
        status, _, reach = h.request_json(self.port, "POST", "/v1/reach", req)
        self.assertEqual(status, 200, reach)
        validate(reach, "reach_response.json")
        self.assertEqual(len(reach["histogram"]["counts"]), 20)
        self.assertEqual(sum(reach["histogram"]["counts"]), reach["configs"])
        self.assertLessEqual(len(reach["directions"]), min(256, reach["configs"]))

    def test_plan_answers_equal_roadmap_query(self):
        for req in self.requests:
            status, _, ans = self.plan(req)
            code, cli = h.query_cli(self.store, "plan", req)
            self.assertEqual(code, 0)
            self.assertEqual(h.without_times(ans), h.without_times(cli))
            if ans["status"] == "ok":
                self.assertEqual(len(ans["waypoints"]), len(ans["cube_path"]))
                self.assertEqual(ans["waypoints"][0]["id"], req["start"]["id"])

    def test_motion_statistics(self):
        with_obstacles = 0
        for req in self.requests:
            # The exact layered answer (its waypoints are roadmap samples); refined answers: tests/plan/refine/refine_test.cpp.
            req = dict(req, options=dict(req.get("options", {}), refine="none"))
            status, _, ans = self.plan(req)
            self.assertEqual(status, 200, ans)
            st = ans["stats"]
            if not req.get("obstacles"):
                self.assertIsNone(st["min_clearance"])
                self.assertEqual(st["edges_checked"], 0)
                continue
            if ans["status"] != "ok":
                continue
            with_obstacles += 1
            # Every motion of the answer was checked; the clearance is positive and at most the waypoints' own.
            self.assertGreaterEqual(st["edges_checked"], len(ans["waypoints"]) - 1)
            self.assertLessEqual(st["edges_rejected"], st["edges_checked"])
            self.assertGreater(st["min_clearance"], 0)
            sphere = req["obstacles"][0]
            for w in ans["waypoints"]:
                _, _, fk = h.request_json(self.port, "POST", "/v1/fk", {"config": {"id": w["id"]}})
                nearest = min(sum((a - b) ** 2 for a, b in zip(p, sphere["center"])) ** 0.5 for p in fk["backbone"])
                self.assertLessEqual(st["min_clearance"], nearest - sphere["radius"] + 1e-9)
            # An arm radius the answer clears leaves it optimal: the same path, its clearance less by the radius.
            if st["min_clearance"] > 0.005 + 1e-4:
                status, _, wider = self.plan(dict(req, options=dict(req.get("options", {}), arm_radius=0.005)))
                self.assertEqual(status, 200, wider)
                self.assertEqual(wider["cost"], ans["cost"])
                self.assertAlmostEqual(wider["stats"]["min_clearance"], st["min_clearance"] - 0.005, delta=2e-5)
        self.assertGreater(with_obstacles, 0)

    def test_bad_inputs_get_their_documented_errors(self):
        good = {"start": {"id": 1}, "goal": {"point": [0.0, 0.0, 0.3]}}
        self.assertError(self.plan(b'{"start": {"id": 1}, "goal":'), 400, "malformed_json")
        self.assertError(self.plan(b"[" * 100000 + b"]" * 100000), 400, "nesting_too_deep")
        self.assertError(self.plan(b" " * (5 << 20)), 413, "payload_too_large")
        body = json.dumps(good).encode()
        chunked = (b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                   b"Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n%x\r\n%s\r\n0\r\n\r\n" % (len(body), body))
        status, _, data = h.raw(self.port, chunked)
        self.assertError((status, None, json.loads(data)), 411, "length_required")
        self.assertError(self.plan(body, extra_headers={"Content-Encoding": "gzip"}), 415, "unsupported_content_encoding")
        self.assertError(self.plan(body, content_type="text/plain"), 415, "unsupported_media_type")
        self.assertError(self.plan(body, content_type=None), 415, "unsupported_media_type")
        msg = self.assertError(self.plan(b'{"start": {"id": 1}, "goal": {"point": [NaN, 0, 0]}}'), 400, "malformed_json")
        msg = self.assertError(self.plan(b'{"start": {"id": 1}, "goal": {"point": [1e400, 0, 0]}}'), 400, "malformed_json")
        self.assertIn("1e400", msg)
        msg = self.assertError(self.plan({"start": {"id": 1}, "goal": {"point": ["0.1", 0, 0]}}), 400, "invalid_field")
        self.assertIn("goal.point[0]", msg)
        msg = self.assertError(self.plan({"start": {"id": "7"}, "goal": good["goal"]}), 400, "invalid_field")
        self.assertIn("start.id", msg)
        msg = self.assertError(self.plan({"goal": good["goal"]}), 400, "missing_field")
        self.assertIn("start", msg)
        msg = self.assertError(self.plan({"start": {"id": 1}, "goal": {}}), 400, "invalid_field")
        msg = self.assertError(self.plan(dict(good, options={"metrik": "angles"})), 400, "unknown_field")
        self.assertIn("options.metrik", msg)
        msg = self.assertError(self.plan({"start": {"id": self.n}, "goal": good["goal"]}), 422, "unknown_configuration")
        self.assertIn("start.id", msg)
        sphere = {"type": "sphere", "center": [0, 0, 0.3], "radius": -0.1}
        msg = self.assertError(self.plan(dict(good, obstacles=[sphere])), 400, "invalid_field")
        self.assertIn("obstacles[0].radius", msg)
        many = [{"type": "sphere", "center": [1, 1, 1], "radius": 0.01}] * 10000
        self.assertError(self.plan(dict(good, obstacles=many)), 400, "too_many_obstacles")
        self.assertError(self.plan(dict(good, options={"timeout_ms": -5})), 400, "invalid_field")
        self.assertError(self.plan(dict(good, options={"max_step": 1.5})), 400, "invalid_field")
        self.assertError(h.request_json(self.port, "POST", "/v1/ik", {"start": {"point": [0, 0, 0.3]}, "goal": good["goal"]}),
                         422, "start_configuration_required")
        self.assertError(h.request_json(self.port, "GET", "/v1/nowhere"), 404, "not_found")
        self.assertError(h.request_json(self.port, "GET", "/v1/plan"), 405, "method_not_allowed")
        self.assertError(h.request_json(self.port, "POST", "/v1/health", {}), 405, "method_not_allowed")
        # Well-formed but impossible geometry is an answer, not an error.
        status, _, ans = self.plan({"start": {"id": 1}, "goal": {"point": [3.0, 0, 0]}})
        self.assertEqual((status, ans["status"], ans["reason"]), (200, "no_path", "goal_outside_workspace"))
        _, fk = h.query_cli(self.store, "fk", {"config": {"id": 1}})
        status, _, ans = self.plan({"start": {"id": 1}, "goal": good["goal"],
                                    "obstacles": [{"type": "sphere", "center": fk["tip"], "radius": 0.02}]})
        self.assertEqual((status, ans["status"], ans["reason"]), (200, "no_path", "start_in_collision"))
        # None of these requests reached the exception handler: no 500 in the access log.
        log = self.server.log_text()
        self.assertNotIn("internal error", log)
        self.assertIsNone(re.search(r" (POST|GET) \S+ 500 ", log), log)
        self.assertRegex(log, r" POST /v1/plan 400 ")  # the access log does list the refusals

    def test_batch_answers_each_query_in_order_with_its_own_errors(self):
        queries = [dict(q) for q in self.requests[:5]]
        queries.insert(2, {"start": {"id": 1.0}, "goal": {"id": 2}})         # its own 400
        queries.insert(4, {"start": {"id": self.n}, "goal": {"id": 2}})       # its own 422
        queries.append({"start": {"id": 5}, "goal": {"id": 900}, "options": {"metric": "angles"}})
        body = {"queries": queries, "options": {"metric": "actuator"}}
        validate(body, "batch_request.json")
        status, _, ans = h.request_json(self.port, "POST", "/v1/plan/batch", body)
        self.assertEqual(status, 200, ans)
        validate(ans, "batch_response.json")
        self.assertEqual(len(ans["results"]), len(queries))
        for i, (q, r) in enumerate(zip(queries, ans["results"])):
            if i == 2:
                self.assertEqual(r["error"]["code"], "invalid_field")
                self.assertIn("queries[2]", r["error"]["message"])
                continue
            if i == 4:
                self.assertEqual(r["error"]["code"], "unknown_configuration")
                continue
            single = dict(q, options=dict({"metric": "actuator"}, **q.get("options", {})))
            code, cli = h.query_cli(self.store, "plan", single)
            self.assertEqual(code, 0)
            self.assertEqual(h.without_times(r), h.without_times(cli), i)
        self.assertEqual(ans["results"][-1]["metric"], "angles")  # a query's own option beats the batch's
        self.assertEqual(ans["results"][0]["metric"], "actuator")
        too_many = {"queries": [{"start": {"id": 1}, "goal": {"id": 2}}] * 65}
        self.assertError(h.request_json(self.port, "POST", "/v1/plan/batch", too_many), 400, "batch_too_large")
        self.assertError(h.request_json(self.port, "POST", "/v1/plan/batch", {"queries": []}), 400, "invalid_field")
        self.assertError(h.request_json(self.port, "POST", "/v1/plan/batch", {"queries": [{}], "x": 1}), 400,
                         "unknown_field")

    def test_thirty_two_concurrent_clients_get_correct_answers(self):
        expected = [h.without_times(self.plan(r)[2]) for r in self.requests]
        failures = []

        def client(k):
            for j in range(6):
                i = (k + j) % len(self.requests)
                status, _, ans = self.plan(self.requests[i])
                if status != 200 or h.without_times(ans) != expected[i]:
                    failures.append((k, j, status))

        threads = [threading.Thread(target=client, args=(k,)) for k in range(32)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.assertEqual(failures, [])


class ReloadAndDrainTest(unittest.TestCase):
    def test_reload_under_load_loses_no_request(self):
        store = h.fresh_dir("reload")
        first = h.build_roadmap(store)
        server = h.Server(store, "--max-in-flight", "64")
        try:
            req = {"start": {"id": 12345}, "goal": {"id": 2345}}
            results, stop = [], threading.Event()

            def client():
                while not stop.is_set():
                    status, _, ans = h.request_json(server.port, "POST", "/v1/plan", req)
                    results.append((status, ans.get("roadmap"), ans.get("status")))

            threads = [threading.Thread(target=client) for _ in range(6)]
            for t in threads:
                t.start()
            h.wait_for("answers before the reload", lambda: len(results) >= 8, 60)
            second = h.build_roadmap(store)  # a new version of the store while the old one is served
            self.assertNotEqual(first["id"], second["id"])
            server.signal(signal.SIGHUP)
            h.wait_for("the new roadmap",
                       lambda: h.request_json(server.port, "GET", "/v1/health")[2]["roadmap"] == second["id"], 20)
            answered = len(results)
            h.wait_for("answers after the reload", lambda: len(results) >= answered + 8, 60)
            stop.set()
            for t in threads:
                t.join()
            self.assertTrue(results)
            self.assertEqual([r for r in results if r[0] != 200 or r[2] != "ok"], [])
            served = {r[1] for r in results}
            self.assertEqual(served, {first["id"], second["id"]})
            self.assertIn("switched from roadmap %s to %s" % (first["id"], second["id"]), server.log_text())
        finally:
            self.assertEqual(server.stop(), 0)

    # Exact queries ("none") on coarse cubes take about half a second: long enough to overlap for sure.
    SLOW = [{"start": {"point": [0.3, 0.0, 0.0]}, "goal": {"point": [-0.3, 0.0, 0.0]}, "options": {"refine": "none"}},
            {"start": {"point": [0.0, 0.3, 0.1]}, "goal": {"point": [0.0, -0.3, 0.1]}, "options": {"refine": "none"}}]

    @classmethod
    def setUpClass(cls):
        cls.slow_store = h.fresh_dir("slow")
        h.build_roadmap(cls.slow_store, samples=16, cube=0.04)

    def test_queries_beyond_the_in_flight_limit_without_a_queue_get_503(self):
        server = h.Server(self.slow_store, "--max-in-flight", "1", "--max-queue", "0", "--threads", "1")
        try:
            barrier, results = threading.Barrier(6), []

            def client(k):
                barrier.wait()
                status, headers, ans = h.request_json(server.port, "POST", "/v1/plan", self.SLOW[k % 2], timeout=60)
                results.append((status, headers.get("retry-after"), ans))

            threads = [threading.Thread(target=client, args=(k,)) for k in range(6)]
            for t in threads:
                t.start()
            for t in threads:
                t.join()
            refused = [r for r in results if r[0] == 503]
            self.assertTrue(refused, "six simultaneous half-second queries against a limit of one")
            for status, retry, ans in refused:
                validate(ans, "error_response.json")
                self.assertEqual((ans["error"]["code"], retry), ("overloaded", "1"))
            self.assertIn(200, [r[0] for r in results])
            self.assertTrue(all(r[0] in (200, 503) for r in results))
        finally:
            self.assertEqual(server.stop(), 0)

    def test_batch_queries_are_admitted_one_by_one(self):
        body = {"queries": [self.SLOW[k % 2] for k in range(4)]}
        server = h.Server(self.slow_store, "--max-in-flight", "1", "--max-queue", "0", "--threads", "2")
        try:
            status, headers, ans = h.request_json(server.port, "POST", "/v1/plan/batch", body, timeout=60)
            self.assertEqual(status, 200, ans)
            codes = [r.get("error", {}).get("code") or r["status"] for r in ans["results"]]
            self.assertIn("ok", codes)
            self.assertIn("overloaded", codes, "two queries of a batch ran at once against one slot and no queue")
            self.assertEqual(headers.get("retry-after"), "1")
        finally:
            server.stop()
        server = h.Server(self.slow_store, "--max-in-flight", "1", "--max-queue", "4", "--threads", "2")
        try:
            status, headers, ans = h.request_json(server.port, "POST", "/v1/plan/batch", body, timeout=60)
            self.assertEqual([r["status"] for r in ans["results"]], ["ok"] * 4)
            self.assertNotIn("retry-after", headers)
        finally:
            server.stop()

    def test_sigterm_drains_in_flight_queries(self):
        server = h.Server(self.slow_store, "--max-in-flight", "64", "--threads", "1")
        results = []

        def client(k):
            try:
                status, _, ans = h.request_json(server.port, "POST", "/v1/plan", self.SLOW[k % 2], timeout=60)
                results.append((status, ans.get("status")))
            except OSError as e:
                results.append(str(e))

        threads = [threading.Thread(target=client, args=(k,)) for k in range(4)]
        for t in threads:
            t.start()
        deadline, seen = time.time() + 10, 0
        while time.time() < deadline and seen < 4:
            seen = h.request_json(server.port, "GET", "/v1/health")[2]["in_flight"]
            time.sleep(0.005)
        self.assertEqual(seen, 4, "all four queries must be in flight when SIGTERM arrives")
        server.signal(signal.SIGTERM)
        for t in threads:
            t.join()
        code = server.proc.wait(30)
        server.log.close()
        self.assertEqual(code, 0)
        self.assertEqual(results, [(200, "ok")] * 4)
        self.assertIn("draining", server.log_text())
        with self.assertRaises(OSError):
            h.request(server.port, "GET", "/v1/health", timeout=2)


if __name__ == "__main__":
    unittest.main(verbosity=2)
