"""Scenes over HTTP (docs/spec.md 12.2): upload once, plans that name them, the budget, limits and errors."""
import json
import os
import random
import signal
import sys
import time
import unittest

import harness as h
import reference_model as ref
from harness import validate

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                                "clients", "python", "src"))
import roadmap_client as rc  # noqa: E402


def without_scene(answer):
    a = h.without_times(answer)
    a.pop("scene", None)
    return a


class ScenesTest(h.ServerTestCase):
    SCRATCH = "scenes"

    @classmethod
    def server_args(cls):
        # Budget 1 MB: about 15,000 cloud points prepared; bodies: plans 64 KB, scenes 2 MB.
        return ("--max-scene-points", "20000", "--scene-budget-mb", "1", "--max-body", "65536",
                "--max-scene-body", "2000000")

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        _, _, cls.info = h.request_json(cls.port, "GET", "/v1/roadmap")
        cls.sphere = {"type": "sphere", "center": [0.0, 0.12, 0.22], "radius": 0.05}
        cls.cloud_points = h.sphere_cloud([0.1, -0.1, 0.2], 0.04, 40, 6)
        cls.cloud = {"type": "points", "points": cls.cloud_points, "radius": 0.01}

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def put(self, name, obstacles, path=None):
        body = {"obstacles": obstacles}
        validate(body, "scene_request.json")
        return h.request_json(self.port, "PUT", path or "/v1/scenes/" + name, body)

    def plan(self, body):
        validate(body, "plan_request.json")
        return h.request_json(self.port, "POST", "/v1/plan", body)

    def test_a_plan_naming_a_scene_answers_as_its_obstacles_inline(self):
        status, _, put = self.put("cell", [self.sphere, self.cloud])
        self.assertIn(status, (200, 201), put)
        validate(put, "scene_response.json")
        self.assertEqual((put["obstacles"], put["points"]), (2, 40))
        rng = random.Random(5)
        changed, compared = 0, 0
        robot = self.info["robot"]
        own = {"type": "box", "center": [-0.1, 0.05, 0.25], "half_extents": [0.03, 0.03, 0.03]}
        for _ in range(10):
            start, goal = rng.randrange(self.n), rng.randrange(self.n)
            for refine in ("auto", "none"):
                base = {"start": {"id": start}, "goal": {"id": goal}, "options": {"refine": refine}}
                named = dict(base, scene="cell", obstacles=[own])
                inline = dict(base, obstacles=[self.sphere, self.cloud, own])
                s1, _, a = self.plan(named)
                s2, _, b = self.plan(inline)
                self.assertEqual(s1, s2, (a, b))
                if s1 != 200:
                    continue
                validate(a, "plan_response.json")
                self.assertEqual(a["scene"], {"name": "cell", "version": put["version"], "digest": put["digest"]})
                self.assertEqual(without_scene(a), without_scene(b))
                _, _, bare = self.plan(base)
                changed += without_scene(bare) != without_scene(a)
                compared += 1
                if a["status"] == "ok":  # clear of the scene, by an independent dense sampling
                    lengths = [w["lengths"] for w in a["waypoints"]]
                    self.assertGreater(ref.min_sphere_clearance(lengths, robot, self.sphere["center"],
                                                                self.sphere["radius"]), 0)
                    for p in self.cloud_points[::4]:
                        self.assertGreater(ref.min_sphere_clearance(lengths, robot, p, 0.01, steps=10), 0)
        self.assertGreater(compared, 5)
        self.assertGreater(changed, 0, "the scene changed no answer: this test would not see it ignored")

    def test_versions_digests_list_get_delete(self):
        s1, _, first = self.put("table", [self.sphere])
        s2, _, second = self.put("table", [self.sphere])
        self.assertEqual((s1, s2), (201, 200))
        self.assertTrue(second["replaced"])
        self.assertGreater(second["version"], first["version"])
        self.assertEqual(second["digest"], first["digest"])
        _, _, other = self.put("shelf", [self.cloud])
        self.assertNotEqual(other["digest"], first["digest"])
        status, _, listed = h.request_json(self.port, "GET", "/v1/scenes")
        self.assertEqual(status, 200)
        validate(listed, "scene_list_response.json")
        names = [s["name"] for s in listed["scenes"]]
        self.assertEqual(names, sorted(names))
        self.assertIn("table", names)
        status, _, one = h.request_json(self.port, "GET", "/v1/scenes/table")
        self.assertEqual((status, one["version"]), (200, second["version"]))
        # The default robot's scenes are also under its robot prefix.
        status, _, prefixed = h.request_json(self.port, "GET", "/v1/robots/default/scenes/table")
        self.assertEqual((status, prefixed["version"]), (200, second["version"]))
        status, _, deleted = h.request_json(self.port, "DELETE", "/v1/scenes/table")
        self.assertEqual(status, 200)
        validate(deleted, "scene_delete_response.json")
        self.assertEqual(deleted["deleted"]["version"], second["version"])
        for method, path in (("GET", "/v1/scenes/table"), ("DELETE", "/v1/scenes/table")):
            status, _, err = h.request_json(self.port, method, path)
            self.assertEqual((status, err["error"]["code"]), (404, "scene_not_found"), path)
            validate(err, "error_response.json")
        status, _, err = self.plan({"start": {"id": 0}, "goal": {"id": 1}, "scene": "table"})
        self.assertEqual((status, err["error"]["code"]), (404, "scene_not_found"))
        self.assertIn("table", err["error"]["message"])

    def test_budget_drops_the_least_recently_used(self):
        big = [{"type": "points", "points": h.sphere_cloud([0.3, 0.3, -0.2], 0.02, 6000, 5), "radius": 0.005}]
        for name in ("lru-a", "lru-b"):
            self.assertEqual(self.put(name, big)[0], 201)
        _, _, before = h.request_json(self.port, "GET", "/v1/scenes")
        # A plan naming lru-a uses it: lru-b is now the least recently used.
        status, _, _ = self.plan({"start": {"id": 0}, "goal": {"id": 1}, "scene": "lru-a"})
        self.assertEqual(status, 200)
        self.assertEqual(self.put("lru-c", big)[0], 201)
        self.assertEqual(h.request_json(self.port, "GET", "/v1/scenes/lru-b")[0], 404)
        self.assertEqual(h.request_json(self.port, "GET", "/v1/scenes/lru-a")[0], 200)
        _, _, after = h.request_json(self.port, "GET", "/v1/scenes")
        self.assertLessEqual(after["bytes"], after["budget_bytes"])
        self.assertGreater(after["dropped"], before["dropped"])
        _, _, metrics = h.request(self.port, "GET", "/metrics")
        self.assertIn(b"roadmap_scenes_dropped_total %d" % after["dropped"], metrics)

    def test_limits_and_errors(self):
        status, _, err = self.put("x", [], path="/v1/scenes/Not-A-Name")
        self.assertEqual((status, err["error"]["code"]), (400, "invalid_scene_name"))
        self.assertNotIn("Not-A-Name", err["error"]["message"])
        cloud = {"type": "points", "points": h.sphere_cloud([0, 0, 0.2], 0.1, 20001, 4), "radius": 0.01}
        status, _, err = self.put("huge", [cloud])
        self.assertEqual((status, err["error"]["code"]), (413, "scene_too_large"), err)
        self.assertIn("20000", err["error"]["message"])
        # A scene body may exceed a plan's limit, never --max-scene-body.
        pts = h.sphere_cloud([0, 0, 0.2], 0.1, 15000, 6)
        body = json.dumps({"obstacles": [{"type": "points", "points": pts, "radius": 0.01}]}).encode()
        self.assertGreater(len(body), 65536)
        self.assertLess(len(body), 2000000)
        self.assertEqual(h.request(self.port, "PUT", "/v1/scenes/wide", body)[0], 201)
        self.assertEqual(h.request_json(self.port, "DELETE", "/v1/scenes/wide")[0], 200)
        status, _, err = h.request_json(self.port, "PUT", "/v1/scenes/wider", body * 20)
        self.assertEqual((status, err["error"]["code"]), (413, "payload_too_large"))
        status, _, err = h.request_json(self.port, "POST", "/v1/plan", body)
        self.assertEqual((status, err["error"]["code"]), (413, "payload_too_large"))
        status, headers, err = h.request_json(self.port, "POST", "/v1/scenes/x", {"obstacles": []})
        self.assertEqual((status, err["error"]["code"]), (405, "method_not_allowed"))
        self.assertEqual(headers.get("allow"), "GET, HEAD, PUT, DELETE")
        status, headers, err = h.request_json(self.port, "DELETE", "/v1/scenes")
        self.assertEqual((status, headers.get("allow")), (405, "GET, HEAD"))
        for bad, code in (({"obstacles": [{"type": "sphere", "center": [0, 0], "radius": 1}]}, "invalid_field"),
                          ({"obstacles": []}, None), ({}, "missing_field"), ({"obstacles": [], "x": 1}, "unknown_field")):
            status, _, answer = h.request_json(self.port, "PUT", "/v1/scenes/checked", bad)
            if code:
                self.assertEqual((status, answer["error"]["code"]), (400, code), bad)
        status, _, err = h.request_json(self.port, "POST", "/v1/plan",
                                        {"start": {"id": 0}, "goal": {"id": 1}, "scene": "No Such"})
        self.assertEqual((status, err["error"]["code"]), (400, "invalid_field"))

    def test_the_python_client_uploads_and_names_scenes(self):
        client = rc.RoadmapClient("http://127.0.0.1:%d" % self.port)
        info = client.put_scene("client-cell", [rc.Sphere(self.sphere["center"], self.sphere["radius"])])
        self.assertIsInstance(info, rc.SceneInfo)
        self.assertEqual((info.obstacles, info.points, info.replaced), (1, 0, False))
        self.assertIn("client-cell", [s.name for s in client.scenes()])
        self.assertEqual(client.scene("client-cell").version, info.version)
        request = rc.PlanRequest(rc.ConfigId(3), rc.ConfigId(self.n - 5), scene="client-cell")
        answer = client.plan(request)
        self.assertEqual(answer.scene, {"name": "client-cell", "version": info.version, "digest": info.digest})
        inline = client.plan(rc.PlanRequest(rc.ConfigId(3), rc.ConfigId(self.n - 5),
                                            obstacles=[rc.Sphere(self.sphere["center"], self.sphere["radius"])]))
        self.assertEqual(without_scene(answer.raw), without_scene(inline.raw))
        client.delete_scene("client-cell")
        with self.assertRaises(rc.ApiError) as gone:
            client.scene("client-cell")
        self.assertEqual((gone.exception.http_status, gone.exception.code), (404, "scene_not_found"))
        with self.assertRaises(rc.InvalidRequest):
            client.put_scene("Bad Name", [])

    def test_a_reload_keeps_the_scenes(self):
        _, _, put = self.put("kept", [self.sphere])
        reloads = self.server.log_text().count("SIGHUP:")
        self.server.signal(signal.SIGHUP)
        h.wait_for("the reload", lambda: self.server.log_text().count("SIGHUP:") > reloads, 30)
        status, _, got = h.request_json(self.port, "GET", "/v1/scenes/kept")
        self.assertEqual((status, got["version"]), (200, put["version"]))


if __name__ == "__main__":
    unittest.main()
