"""Work a request can cause is bounded before it is spent: distance fields within one byte budget per query or
scene, parsed bodies within --max-parsed-mb, one deadline from a request's arrival that reaches parsing, field
building and motion checks, repeated points read once, a client that leaves freeing its slot; and the answers
that must keep their meaning: max_step in the default mode, FK at the lengths given."""
import json
import re
import socket
import time
import unittest

import harness as h
import reference_model as ref


def rss_kb(pid, field="VmRSS"):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    raise RuntimeError("no %s for %d" % (field, pid))


def points_body(points):
    """A JSON array of points written as text directly (json.dumps of a million lists is slow)."""
    return "[" + ",".join("[%.6f,%.6f,%.6f]" % tuple(p) for p in points) + "]"


class BoundedWorkTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.store = h.fresh_dir("bounded")
        cls.summary = h.build_roadmap(cls.store, samples=12, cube=0.04)
        cls.server = h.Server(cls.store, "--max-in-flight", "2", "--max-scene-points", "1000000",
                              "--max-scene-body", "40000000", "--max-timeout-ms", "60000", "--max-batch-ms", "3000")
        cls.port = cls.server.port
        cls.pid = cls.server.proc.pid
        _, _, cls.info = h.request_json(cls.port, "GET", "/v1/roadmap")
        box = cls.info["bounding_box"]
        cls.low, cls.high = box["min"], box["max"]

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def corner_clouds(self, count):
        """`count` clouds of two points at opposite corners of the workspace: each spans the whole field region."""
        return [{"type": "points", "points": [list(self.low), list(self.high)], "radius": 0.001 * (k + 1)}
                for k in range(count)]

    def test_distance_fields_of_a_scene_share_one_byte_budget(self):
        before = rss_kb(self.pid)
        status, _, put = h.request_json(self.port, "PUT", "/v1/scenes/corners", {"obstacles": self.corner_clouds(64)})
        self.assertIn(status, (200, 201), put)
        grew_mb = (rss_kb(self.pid) - before) / 1024.0
        # The default --field-bytes (32 MiB) holds every field of the scene together, points and trees beside.
        self.assertLess(put["bytes"], 40 << 20, put)
        self.assertLess(grew_mb, 120, "the server grew by %.0f MB for a 64-cloud scene" % grew_mb)
        h.request_json(self.port, "DELETE", "/v1/scenes/corners")

    def test_a_plan_with_many_wide_clouds_answers_by_its_own_deadline(self):
        body = {"start": {"id": 5}, "goal": {"point": [0.1, 0.1, 0.25]}, "obstacles": self.corner_clouds(64),
                "options": {"timeout_ms": 1}}
        t0 = time.monotonic()
        status, _, answer = h.request_json(self.port, "POST", "/v1/plan", body)
        elapsed = time.monotonic() - t0
        self.assertLess(elapsed, 2.0, "a plan asking timeout_ms 1 answered after %.2f s" % elapsed)
        # Its deadline passed while its clouds were read: their fields were never all built.
        self.assertEqual((status, answer["error"]["code"]), (504, "deadline_exceeded"), answer)
        self.assertIn("while its obstacles were read", answer["error"]["message"])

    def test_a_body_whose_document_would_be_huge_is_refused_before_it_is_built(self):
        before = rss_kb(self.pid, "VmHWM")
        body = ('{"obstacles": [' + ",".join(["{}"] * 5000000) + "]}").encode()  # 15 MB of empty objects
        status, _, answer = h.request_json(self.port, "PUT", "/v1/scenes/empties", body)
        self.assertEqual((status, answer["error"]["code"]), (413, "payload_too_large"), answer)
        self.assertIn("--max-parsed-mb", answer["error"]["message"])
        grew_mb = (rss_kb(self.pid, "VmHWM") - before) / 1024.0
        self.assertLess(grew_mb, 200, "the server's peak grew by %.0f MB" % grew_mb)

    def test_a_scene_of_one_point_repeated_costs_one_point(self):
        point = [0.05, 0.05, 0.2]
        body = ('{"obstacles": [{"type": "points", "radius": 0.01, "points": ' +
                points_body([point] * 1000000) + "}]}").encode()
        status, _, put = h.request_json(self.port, "PUT", "/v1/scenes/copies", body, timeout=120)
        self.assertIn(status, (200, 201), put)
        self.assertEqual(put["points"], 1)
        plan = {"start": {"id": 5}, "goal": {"point": [-0.1, 0.1, 0.2]}, "scene": "copies",
                "options": {"timeout_ms": 300}}
        t0 = time.monotonic()
        status, _, answer = h.request_json(self.port, "POST", "/v1/plan", plan)
        self.assertLess(time.monotonic() - t0, 3.0, answer)
        # The same plan with the one point inline answers the same path.
        inline = dict(plan)
        del inline["scene"]
        inline["obstacles"] = [{"type": "points", "radius": 0.01, "points": [point]}]
        _, _, alone = h.request_json(self.port, "POST", "/v1/plan", inline)
        if status == 200 and answer["status"] == "ok" and not answer["stats"].get("deadline_hit"):
            self.assertEqual(answer["waypoints"], alone["waypoints"])
        h.request_json(self.port, "DELETE", "/v1/scenes/copies")

    def test_inline_repeated_points_are_read_once(self):
        point = [0.05, 0.05, 0.2]
        body = ('{"start": {"id": 5}, "goal": {"point": [-0.1, 0.1, 0.2]}, "options": {"timeout_ms": 1000}, '
                '"obstacles": [{"type": "points", "radius": 0.01, "points": ' + points_body([point] * 100000) + "}]}")
        t0 = time.monotonic()
        status, _, answer = h.request_json(self.port, "POST", "/v1/plan", body.encode())
        self.assertLess(time.monotonic() - t0, 3.0, answer)
        self.assertEqual(status, 200, answer)

    def dense_cluster(self, name, count):
        """A scene of `count` distinct points in a 2 cm ball where the arm passes: each motion beside it costs
        many exact distances, so plans and batches run long unless every check looks at the deadline."""
        import random
        rng = random.Random(9)
        pts = []
        while len(pts) < count:
            p = [rng.uniform(-0.02, 0.02) for _ in range(3)]
            if sum(x * x for x in p) <= 0.0004:
                pts.append([p[0], 0.05 + p[1], 0.2 + p[2]])
        body = '{"obstacles": [{"type": "points", "radius": 0.005, "points": ' + points_body(pts) + "}]}"
        status, _, put = h.request_json(self.port, "PUT", "/v1/scenes/" + name, body.encode(), timeout=120)
        self.assertIn(status, (200, 201), put)
        return {"start": {"point": [0.1, -0.05, 0.2]}, "goal": {"point": [-0.1, 0.15, 0.2]}, "scene": name,
                "options": {"timeout_ms": 60000, "refine": "none"}}

    def test_a_batch_beside_a_dense_cloud_ends_within_its_total_time(self):
        slow = self.dense_cluster("cluster-batch", 300000)
        del slow["options"]["refine"]  # the default answer: its stages' motion checks beside the cloud
        t0 = time.monotonic()
        status, _, answer = h.request_json(self.port, "POST", "/v1/plan/batch", {"queries": [slow] * 16}, timeout=120)
        elapsed = time.monotonic() - t0
        self.assertEqual(status, 200, answer)
        self.assertLess(elapsed, 3.0 + 2.0, "a batch with --max-batch-ms 3000 took %.1f s" % elapsed)
        h.request_json(self.port, "DELETE", "/v1/scenes/cluster-batch")

    def test_clients_that_leave_free_their_slots(self):
        slow = json.dumps(self.dense_cluster("cluster-leave", 1000000)).encode()
        sockets = []
        for _ in range(2):  # both computing slots (--max-in-flight 2)
            s = socket.create_connection(("127.0.0.1", self.port))
            s.sendall(b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                      b"Content-Length: %d\r\n\r\n" % len(slow) + slow)
            sockets.append(s)
        deadline = time.monotonic() + 10
        while h.request_json(self.port, "GET", "/v1/health")[2]["in_flight"] < 2 and time.monotonic() < deadline:
            time.sleep(0.02)
        time.sleep(0.3)  # into the queries' motion checks
        for s in sockets:
            s.close()
        t0 = time.monotonic()
        status, _, answer = h.request_json(self.port, "POST", "/v1/plan",
                                           {"start": {"id": 5}, "goal": {"point": [0.1, 0.1, 0.25]}}, timeout=60)
        self.assertEqual(status, 200, answer)
        waited = time.monotonic() - t0
        self.assertLess(waited, 1.5, "a plan waited %.2f s for the slots of two clients gone" % waited)
        h.request_json(self.port, "DELETE", "/v1/scenes/cluster-leave")

    def test_a_body_left_unread_is_never_taken_for_a_request(self):
        inner = b"GET /v1/health HTTP/1.1\r\nHost: x\r\n\r\n"

        def one_answer(sock):
            data = b""
            while b"\r\n\r\n" not in data:
                data += sock.recv(65536)
            head, _, rest = data.partition(b"\r\n\r\n")
            length = int(re.search(rb"(?i)content-length:\s*(\d+)", head).group(1))
            while len(rest) < length:
                rest += sock.recv(65536)
            return int(head.split()[1]), rest[:length], rest[length:]

        for method, path in ((b"POST", b"/v1/robots/nope/plan"), (b"PUT", b"/v1/robots/nope/scenes/x")):
            with socket.create_connection(("127.0.0.1", self.port), timeout=10) as s:
                s.sendall(method + b" " + path + b" HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                          b"Content-Length: %d\r\n\r\n" % len(inner) + inner)
                status, _, extra = one_answer(s)
                self.assertEqual((status, extra), (404, b""))
                # The connection goes on with the client's next request: the refused body was no request.
                s.sendall(b"GET /v1/roadmap HTTP/1.1\r\nHost: x\r\n\r\n")
                status, body, extra = one_answer(s)
                self.assertEqual(status, 200)
                self.assertIn(b'"configurations"', body)
                self.assertEqual(extra, b"")

    def test_max_step_bounds_every_motion_of_the_default_answer(self):
        disc = self.info["discretization"]
        step = (disc["length_max"] - disc["length_min"]) / (disc["samples_per_actuator"] - 1)
        start, goal = {"id": 5}, {"point": [0.1, 0.1, 0.25]}
        status, _, none0 = h.request_json(self.port, "POST", "/v1/plan",
                                          {"start": start, "goal": goal, "options": {"max_step": 0}})
        self.assertEqual((status, none0["status"], none0["stats"]["stage"]), (200, "no_path", "roadmap"), none0)
        status, _, answer = h.request_json(self.port, "POST", "/v1/plan",
                                           {"start": start, "goal": goal, "options": {"max_step": 3}})
        self.assertEqual((status, answer["status"]), (200, "ok"), answer)
        self.assertEqual(answer["stats"]["stage"], "roadmap")
        for a, b in zip(answer["waypoints"], answer["waypoints"][1:]):
            self.assertIsNotNone(b["id"])
            for sa, sb in zip(a["lengths"], b["lengths"]):
                for la, lb in zip(sa[:2], sb[:2]):
                    self.assertLessEqual(abs(lb - la), 3 * step + 1e-12, (a, b))

    def test_fk_of_a_refined_waypoint_is_its_own_tip(self):
        status, _, answer = h.request_json(self.port, "POST", "/v1/plan",
                                           {"start": {"id": 5}, "goal": {"point": [0.1, 0.1, 0.25]}})
        self.assertEqual(answer["status"], "ok", answer)
        refined = [w for w in answer["waypoints"] if w["id"] is None]
        self.assertTrue(refined, answer)
        robot = self.info["robot"]
        for w in refined:
            status, _, fk = h.request_json(self.port, "POST", "/v1/fk", {"config": {"lengths": w["lengths"]}})
            self.assertEqual(status, 200, fk)
            self.assertIsNone(fk["id"])
            self.assertIn("nearest_id", fk)
            for k in range(3):
                self.assertAlmostEqual(fk["tip"][k], w["tip"][k], delta=1e-12)
            model_tip = ref.tip(w["lengths"], robot)
            for k in range(3):
                self.assertAlmostEqual(fk["tip"][k], model_tip[k], delta=1e-9)


if __name__ == "__main__":
    unittest.main()
