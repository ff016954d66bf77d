"""Answers at the deadline (docs/spec.md 12.1): a hard query cut short answers its best certified path,
status ok, optimal false, stats.deadline_hit; a query with nothing certified in time answers 504."""
import math
import random
import unittest

import harness as h
from harness import validate

L, R = 0.15, 0.0125  # the default robot (docs/spec.md 1)


def section_point(l1, l2, xi):
    """Position and, at xi = 1, rotation of a section's frame at arc fraction xi (docs/spec.md 1)."""
    theta = math.atan2(math.sqrt(3) * l2, 2 * l1 - l2)
    phi = 2 * math.sqrt(max(0.0, l1 * l1 - l1 * l2 + l2 * l2)) / (R * math.sqrt(3))
    a = xi * phi
    if abs(a) < 1e-9:
        bend, along = 0.0, L * xi
    else:
        bend, along = L * xi * (1 - math.cos(a)) / a, L * xi * math.sin(a) / a
    c, s = math.cos(theta), math.sin(theta)
    p = [bend * c, bend * s, along]
    ca = math.cos(a) - 1
    rot = [[1 + c * c * ca, c * s * ca, c * math.sin(a)],
           [c * s * ca, 1 + s * s * ca, s * math.sin(a)],
           [-c * math.sin(a), -s * math.sin(a), math.cos(a)]]
    return p, rot


def backbone(lengths, per_section=24):
    """Points along the three arcs, by the chain of docs/spec.md 1, independently of the server."""
    pos, rot = [0.0, 0.0, 0.0], [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]
    points = [list(pos)]
    for l1, l2 in lengths:
        for k in range(1, per_section + 1):
            p, _ = section_point(l1, l2, k / per_section)
            points.append([pos[i] + sum(rot[i][j] * p[j] for j in range(3)) for i in range(3)])
        p, r = section_point(l1, l2, 1.0)
        pos = [pos[i] + sum(rot[i][j] * p[j] for j in range(3)) for i in range(3)]
        rot = [[sum(rot[i][k] * r[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    return points


def sampled_clearance(waypoints, spheres, samples=200):
    """Smallest distance from a sampled backbone point to a sphere's surface over each linear motion."""
    best = math.inf
    for a, b in zip(waypoints, waypoints[1:]):
        for k in range(samples + 1):
            s = k / samples
            q = [[a[j][i] + s * (b[j][i] - a[j][i]) for i in range(2)] for j in range(3)]
            for p in backbone(q):
                for sp in spheres:
                    best = min(best, math.dist(p, sp["center"]) - sp["radius"])
    return best


class DeadlineTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.store = h.fresh_dir("deadline")
        cls.n = h.build_roadmap(cls.store, samples=12, cube=0.03)["configurations"]
        cls.server = h.Server(cls.store)
        cls.port = cls.server.port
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
        for sweep in range(4):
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
                    self.assertGreater(sampled_clearance(lengths, spheres), 0.0)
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
