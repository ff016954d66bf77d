"""Answers at the deadline (docs/spec.md 12.1): a hard query cut short answers its best certified path,
status ok, optimal false, stats.deadline_hit; a query with nothing certified in time answers 504."""
import math
import random
import unittest

import harness as h
import reference_model as ref
from harness import validate

def sampled_clearance(waypoints, robot, spheres):
    """Smallest distance from a sampled backbone point to a sphere's surface over each linear motion."""
    return min(ref.min_sphere_clearance(waypoints, robot, sp["center"], sp["radius"], steps=200, per_section=24)
               for sp in spheres)


class DeadlineTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.store = h.fresh_dir("deadline")
        cls.n = h.build_roadmap(cls.store, samples=12, cube=0.03)["configurations"]
        cls.server = h.Server(cls.store)
        cls.port = cls.server.port
        cls.robot = h.request_json(cls.port, "GET", "/v1/roadmap")[2]["robot"]
        cls.hard = cls.hardest_case()

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    @classmethod
    def plan(cls, body):
        validate(body, "plan_request.json")
        return h.request_json(cls.port, "POST", "/v1/plan", body)

    @classmethod
    def hardest_case(cls):
        """Of seeded queries with a big sphere grazing the arm at a waypoint of the obstacle-free answer, the
        one whose exact answer rejects the most motions (a count, not a time: the same on every machine)."""
        rng = random.Random(5)
        best = None
        for _ in range(12):
            start, goal = rng.randrange(cls.n), rng.randrange(cls.n)
            free = {"start": {"id": start}, "goal": {"id": goal}, "options": {"refine": "none"}}
            status, _, ans = cls.plan(free)
            if status != 200 or ans["status"] != "ok" or len(ans["waypoints"]) < 4:
                continue
            spheres = []
            for w in rng.sample(ans["waypoints"][1:-1], 1):
                _, _, fk = h.request_json(cls.port, "POST", "/v1/fk", {"config": {"id": w["id"]}})
                p = fk["backbone"][rng.randrange(10, 31)]
                radius = 0.1 + 0.1 * rng.random()
                d = [rng.uniform(-1, 1) for _ in range(3)]
                norm = math.sqrt(sum(x * x for x in d))
                gap = 0.001 + 0.003 * rng.random()
                spheres.append({"type": "sphere", "center": [p[i] + d[i] / norm * (radius + gap) for i in range(3)],
                                "radius": radius})
            req = dict(free, obstacles=spheres, options={"refine": "none", "timeout_ms": 60000})
            status, _, exact = cls.plan(req)
            if status != 200 or exact["status"] != "ok":
                continue
            if best is None or exact["stats"]["edges_rejected"] > best[1]["stats"]["edges_rejected"]:
                best = (req, exact)
        return best

    def test_the_hard_case_is_hard(self):
        self.assertIsNotNone(self.hard)
        self.assertGreater(self.hard[1]["stats"]["edges_rejected"], 100, self.hard[1]["stats"])
        self.assertTrue(self.hard[1]["optimal"])
        self.assertNotIn("deadline_hit", self.hard[1]["stats"])

    def test_cut_short_answers_a_certified_path(self):
        req, exact = self.hard
        spheres = req["obstacles"]
        cut = 0
        # Budgets around the exact answer's own time (measured once, so the sweep is repeated): every answer is
        # a 504, the optimum, or a certified path cut short that never costs less than the optimum.
        for sweep in range(10):  # the deadline counts from arrival: a short one is often spent before the search
            if cut:
                break
            for fraction in (0.9, 0.6, 0.4, 0.25, 0.15, 0.1, 0.06, 0.04, 0.025, 0.015):
                for mode in ("none", "cubes", None):
                    options = {"timeout_ms": max(0.05, fraction * exact["stats"]["time_ms"])}
                    if mode:
                        options["refine"] = mode
                    status, _, ans = self.plan(dict(req, options=options))
                    if status == 504:
                        validate(ans, "error_response.json")
                        self.assertEqual(ans["error"]["code"], "deadline_exceeded")
                        continue
                    self.assertEqual(status, 200, ans)
                    validate(ans, "plan_response.json")
                    self.assertEqual(ans["status"], "ok")
                    lengths = [[s[:2] for s in w["lengths"]] for w in ans["waypoints"]]
                    self.assertGreater(sampled_clearance(lengths, self.robot, spheres), 0.0)
                    if mode == "none":
                        self.assertGreaterEqual(ans["cost"], exact["cost"] - 1e-12)
                        if ans["optimal"]:
                            self.assertEqual(ans["cost"], exact["cost"])
                        else:
                            self.assertTrue(ans["stats"].get("deadline_hit"), ans["stats"])
                            cut += 1
                    elif not ans["stats"].get("deadline_hit"):
                        self.assertTrue(ans["optimal"] or mode is None)
        self.assertGreater(cut, 0, "no answer was cut short by its deadline")

    def test_nothing_certified_in_time_answers_504(self):
        req, _ = self.hard
        for mode in ("none", None):
            options = {"timeout_ms": 0.01}
            if mode:
                options["refine"] = mode
            status, _, ans = self.plan(dict(req, options=options))
            self.assertEqual(status, 504, ans)
            validate(ans, "error_response.json")
            self.assertEqual(ans["error"]["code"], "deadline_exceeded")


if __name__ == "__main__":
    unittest.main()
