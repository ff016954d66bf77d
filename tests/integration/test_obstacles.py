"""Obstacle kinds over HTTP: box, capsule, points next to sphere; their errors and limits."""
import json
import random
import unittest

import harness as h
from harness import validate




class ObstacleKindsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.store = h.fresh_dir("obstacles")
        cls.summary = h.build_roadmap(cls.store)
        cls.server = h.Server(cls.store, "--max-points", "30000")
        cls.port = cls.server.port
        cls.n = cls.summary["configurations"]

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def plan(self, body, path="/v1/plan"):
        if isinstance(body, dict):
            validate(body, "plan_request.json")
        return h.request_json(self.port, "POST", path, body)

    def kinds_around(self, c, r):
        return {
            "sphere": {"type": "sphere", "center": c, "radius": r},
            "box": {"type": "box", "center": c, "half_extents": [r, 0.5 * r, 0.8 * r], "rotation": [0.9, 0.1, 0.3, 0.2]},
            "capsule": {"type": "capsule", "a": [c[0] - r, c[1], c[2]], "b": [c[0] + r, c[1], c[2]], "radius": 0.6 * r},
            "points": {"type": "points", "points": h.sphere_cloud(c, r, 2000, 6), "radius": 0.01},
        }

    def test_every_kind_plans_and_answers_to_the_schemas(self):
        rng = random.Random(13)
        seen = {}
        for i in range(12):
            _, fk = h.query_cli(self.store, "fk", {"config": {"id": rng.randrange(self.n)}})
            for kind, ob in self.kinds_around(fk["tip"], 0.06).items():
                req = {"start": {"id": rng.randrange(self.n)}, "goal": {"id": rng.randrange(self.n)}, "obstacles": [ob]}
                status, _, ans = self.plan(req)
                self.assertEqual(status, 200, ans)
                validate(ans, "plan_response.json")
                code, cli = h.query_cli(self.store, "plan", req)
                self.assertEqual(h.without_times(ans), h.without_times(cli))
                seen.setdefault(kind, set()).add(ans["status"] if ans["status"] == "ok" else ans["reason"])
                status, _, ik = self.plan(req, "/v1/ik")
                self.assertEqual(status, 200, ik)
                validate(ik, "ik_response.json")
        for kind in ("sphere", "box", "capsule", "points"):
            self.assertIn("ok", seen[kind], kind)

    def test_a_start_inside_each_kind_collides(self):
        _, fk = h.query_cli(self.store, "fk", {"config": {"id": 7}})
        for kind, ob in self.kinds_around(fk["tip"], 0.03).items():
            if kind == "points":
                ob["points"].append(fk["tip"])  # a point on the arm
            status, _, ans = self.plan({"start": {"id": 7}, "goal": {"id": 11}, "obstacles": [ob]})
            self.assertEqual((status, ans.get("reason")), (200, "start_in_collision"), kind)

    def test_an_empty_cloud_is_valid_and_avoids_nothing(self):
        req = {"start": {"id": 3}, "goal": {"id": 999}}
        _, _, free = self.plan(req)
        status, _, ans = self.plan(dict(req, obstacles=[{"type": "points", "points": [], "radius": 0.01}]))
        self.assertEqual(status, 200)
        self.assertEqual(h.without_times(ans), h.without_times(free))

    def test_bad_obstacles_name_the_field(self):
        good = {"start": {"id": 1}, "goal": {"point": [0.0, 0.0, 0.3]}}

        def error(ob, code="invalid_field"):
            status, _, body = h.request_json(self.port, "POST", "/v1/plan",
                                             dict(good, obstacles=[{"type": "sphere", "center": [1, 1, 1], "radius": 0.1}] * 2 + [ob]))
            self.assertEqual(status, 400, body)
            validate(body, "error_response.json")
            self.assertEqual(body["error"]["code"], code, body)
            return body["error"]["message"]

        self.assertIn("obstacles[2].half_extents[1] must be positive",
                      error({"type": "box", "center": [0, 0, 0], "half_extents": [0.1, 0, 0.1]}))
        self.assertIn("obstacles[2].half_extents", error({"type": "box", "center": [0, 0, 0], "half_extents": [0.1, 0.1]}))
        self.assertIn("obstacles[2].rotation", error({"type": "box", "center": [0, 0, 0], "half_extents": [1, 1, 1],
                                                     "rotation": [0, 0, 0, 0]}))
        self.assertIn("obstacles[2].rotation", error({"type": "box", "center": [0, 0, 0], "half_extents": [1, 1, 1],
                                                     "rotation": [1, 0, 0]}))
        self.assertIn("obstacles[2].b", error({"type": "capsule", "a": [0, 0, 0], "radius": 0.1}, "missing_field"))
        self.assertIn("obstacles[2].radius", error({"type": "capsule", "a": [0, 0, 0], "b": [0, 0, 1], "radius": -1}))
        self.assertIn("obstacles[2].points[1]", error({"type": "points", "points": [[0, 0, 0], [0, 0]], "radius": 0.1}))
        self.assertIn("obstacles[2].points[0][2]", error({"type": "points", "points": [[0, 0, "x"]], "radius": 0.1}))
        self.assertIn("obstacles[2].type", error({"type": "cylinder", "center": [0, 0, 0]}))
        self.assertIn("obstacles[2].centre", error({"type": "box", "center": [0, 0, 0], "half_extents": [1, 1, 1],
                                                   "centre": [1, 2, 3]}, "unknown_field"))
        big = [[0.001 * i, 0, 1] for i in range(20000)]
        msg = error({"type": "points", "points": big + big, "radius": 0.01}, "too_many_points")
        self.assertIn("obstacles[2].points", msg)
        self.assertIn("30000", msg)

    def test_a_twenty_thousand_point_cloud_fits_the_body_limit(self):
        _, fk = h.query_cli(self.store, "fk", {"config": {"id": 4321}})
        pts = h.sphere_cloud(fk["tip"], 0.1, 20000, 6)
        body = json.dumps({"start": {"id": 5}, "goal": {"id": 77},
                           "obstacles": [{"type": "points", "points": pts, "radius": 0.005}]}).encode()
        self.assertGreater(len(body), 500000)
        status, _, ans = self.plan(body)
        self.assertEqual(status, 200, ans)
        validate(ans, "plan_response.json")

    def test_voxel_size_keeps_the_point_nearest_each_voxel_centre(self):
        # The downsampled cloud computed here, sent as is, must give the same answer.
        import math
        rng = random.Random(29)
        _, fk = h.query_cli(self.store, "fk", {"config": {"id": 2024}})
        pts = h.sphere_cloud(fk["tip"], 0.08, 6000, 6)
        pts += [pts[rng.randrange(len(pts))] for _ in range(200)]  # exact duplicates: the first one stays
        voxel = 0.02
        kept = {}
        for i, p in enumerate(pts):
            cell = tuple(math.floor(c / voxel) for c in p)
            d2 = sum((c - voxel * (k + 0.5)) ** 2 for c, k in zip(p, cell))
            if cell not in kept or d2 < kept[cell][0]:
                kept[cell] = (d2, i)
        reduced = [pts[i] for i in sorted(i for _, i in kept.values())]
        self.assertLess(len(reduced), len(pts) // 4)
        for goal in (77, 4096, 12345):
            req = {"start": {"id": 5}, "goal": {"id": goal}, "options": {"refine": "none"}}
            status, _, a = self.plan(dict(req, obstacles=[{"type": "points", "points": pts, "radius": 0.02,
                                                           "voxel_size": voxel}]))
            self.assertEqual(status, 200, a)
            _, _, b = self.plan(dict(req, obstacles=[{"type": "points", "points": reduced, "radius": 0.02}]))
            self.assertEqual(h.without_times(a), h.without_times(b))

    def test_bad_voxel_sizes_name_the_field(self):
        base = {"start": {"id": 1}, "goal": {"id": 2}}
        for value, words in ((0, "must lie in [0.0001, 1.0]"), (5, "must lie in [0.0001, 1.0]"),
                             ("1cm", "must be a number")):
            status, _, body = h.request_json(self.port, "POST", "/v1/plan", dict(base, obstacles=[
                {"type": "points", "points": [[0, 0, 1]], "radius": 0.01, "voxel_size": value}]))
            self.assertEqual(status, 400, body)
            validate(body, "error_response.json")
            self.assertEqual(body["error"]["code"], "invalid_field")
            self.assertIn("obstacles[0].voxel_size " + words, body["error"]["message"])

    def test_answers_are_the_same_without_the_distance_field(self):
        plain = h.Server(self.store, "--max-points", "30000", "--field-bytes", "0")
        try:
            rng = random.Random(31)
            for i in range(6):
                _, fk = h.query_cli(self.store, "fk", {"config": {"id": rng.randrange(self.n)}})
                req = {"start": {"id": rng.randrange(self.n)}, "goal": {"id": rng.randrange(self.n)},
                       "obstacles": [self.kinds_around(fk["tip"], 0.07)["points"]],
                       "options": {"refine": "none", "arm_radius": 0.005 * (i % 2)}}
                status, _, fielded = self.plan(req)
                self.assertEqual(status, 200, fielded)
                status, _, tree = h.request_json(plain.port, "POST", "/v1/plan", req)
                self.assertEqual(status, 200, tree)
                self.assertEqual(h.without_times(fielded), h.without_times(tree))
        finally:
            plain.stop()


if __name__ == "__main__":
    unittest.main(verbosity=2)
