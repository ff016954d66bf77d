"""A mixed fleet in one store, served by one server: a two-section, a three-section and a four-section arm, each
section with its own geometry and sampling (tests/fixtures/fleet-sections/, built by one `roadmap-build --batch`).
Every answer is checked against reference_model.py, written from the spec: the robots and their sections, forward
kinematics, plans (their cost, cubes, start and goal), clearance of a sphere, trajectories over 3 n actuators, and
the refusal of configurations that are not the robot's."""
import json
import math
import os
import random
import subprocess
import unittest

import harness as h
import reference_model as ref

FIXTURES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "fixtures", "fleet-sections")


def load_descriptions():
    out = {}
    for name in sorted(os.listdir(FIXTURES)):
        with open(os.path.join(FIXTURES, name)) as f:
            d = json.load(f)
        out[d["name"]] = d
    return out


ROBOTS = load_descriptions()


def per_section(value, n):
    return list(value) if isinstance(value, list) else [value] * n


def cube_step(a, b):
    return max(abs(x - y) for x, y in zip(a, b))


class Arm:
    """The model of one fixture robot: its sections, samples and cube size."""

    def __init__(self, description):
        self.description = description
        self.sections = ref.sections_of(description)
        self.n = len(self.sections)
        self.samples = ref.arm_samples(description)
        self.configurations = ref.configurations(self.samples)
        self.d = ref.section_discretizations(description)[0]["cube_size"]

    def lengths(self, config_id):
        return ref.lengths_of(config_id, self.samples)

    def tip(self, lengths):
        return ref.tip(lengths, self.sections)

    def cube(self, lengths):
        return ref.cube_of(self.tip(lengths), self.d)


ARMS = {name: Arm(d) for name, d in ROBOTS.items()}


class FleetSectionsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = h.fresh_dir("fleet-sections")
        cls.store = os.path.join(cls.dir, "store")
        out = subprocess.run([h.BUILD, "--out", cls.store, "--batch", FIXTURES, "--json"], check=True,
                             capture_output=True, text=True)
        cls.summary = {r["name"]: r for r in json.loads(out.stdout)["robots"]}
        cls.server = h.Server(cls.store)

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()

    def call(self, robot, method, endpoint, body=None):
        return h.request_json(self.server.port, method, "/v1/robots/%s/%s" % (robot, endpoint), body)

    def plan(self, robot, req):
        status, _, ans = self.call(robot, "POST", "plan", req)
        self.assertEqual(status, 200, ans)
        return ans

    def assertLengthsEqual(self, got, expected, places=12):
        self.assertEqual(len(got), len(expected))
        for g, e in zip(got, expected):
            self.assertAlmostEqual(g[0], e[0], places=places)
            self.assertAlmostEqual(g[1], e[1], places=places)
            if len(g) == 3:
                self.assertAlmostEqual(g[2], -(e[0] + e[1]), places=places)

    def test_the_batch_builds_each_robot_with_the_models_configurations(self):
        for name, arm in ARMS.items():
            self.assertEqual((self.summary[name]["status"], self.summary[name]["configurations"]),
                             ("built", arm.configurations), name)

    def test_robots_lists_every_robot_ready(self):
        status, _, ans = h.request_json(self.server.port, "GET", "/v1/robots")
        self.assertEqual(status, 200, ans)
        h.validate(ans, "robots_response.json")
        self.assertEqual([r["name"] for r in ans["robots"]], sorted(ROBOTS))
        for r in ans["robots"]:
            self.assertTrue(r["ready"], r)
            self.assertEqual(r["roadmap"], self.summary[r["name"]]["roadmap_id"])
            self.assertEqual(r["fingerprint"], self.summary[r["name"]]["fingerprint"])

    def test_roadmap_shows_each_robots_sections(self):
        for name, arm in ARMS.items():
            with self.subTest(robot=name):
                status, _, info = self.call(name, "GET", "roadmap")
                self.assertEqual(status, 200, info)
                h.validate(info, "roadmap_response.json")
                self.assertEqual(info["configurations"], arm.configurations)
                self.assertEqual(info["cube_size"], arm.d)
                identical = all(s == arm.sections[0] for s in arm.sections) and arm.n == 3
                if identical:  # three identical sections: the legacy form, whatever form the file had
                    self.assertNotIn("sections", info["robot"])
                    shown = [info["robot"]] * 3
                    self.assertEqual(info["samples_per_section"], len(arm.samples[0]))
                else:
                    shown = info["robot"]["sections"]
                    self.assertEqual(per_section(info["samples_per_section"], arm.n), [len(s) for s in arm.samples])
                self.assertEqual(len(shown), arm.n)
                for got, mine in zip(shown, arm.sections):
                    for key in ("L", "r", "sigma", "gamma"):
                        self.assertAlmostEqual(got[key], mine[key], places=12, msg=key)
                    self.assertEqual(got["ellipse"], mine["ellipse"])
                discs = ref.section_discretizations(arm.description)
                for key in ("samples_per_actuator", "length_min", "length_max"):
                    shown_values = per_section(info["discretization"][key], arm.n)
                    self.assertEqual(len(shown_values), arm.n, key)
                    for g, d in zip(shown_values, discs):
                        self.assertAlmostEqual(g, d[key], places=12, msg=key)

    def test_fk_of_random_configurations_equals_the_model(self):
        rng = random.Random(11)
        for name, arm in ARMS.items():
            ids = [0, arm.configurations - 1] + [rng.randrange(arm.configurations) for _ in range(38)]
            worst = 0.0
            for config_id in ids:
                status, _, fk = self.call(name, "POST", "fk", {"config": {"id": config_id}})
                self.assertEqual(status, 200, fk)
                h.validate(fk, "fk_response.json")
                lengths = arm.lengths(config_id)
                self.assertLengthsEqual(fk["lengths"], lengths)
                self.assertEqual(len(fk["arcs"]), arm.n)
                for a, (theta, phi) in zip(fk["arcs"], ref.arcs(lengths, arm.sections)):
                    self.assertAlmostEqual(a["phi"], phi, places=9)
                    if phi > 1e-9:
                        self.assertAlmostEqual(math.remainder(a["theta"] - theta, 2 * math.pi), 0.0, places=9)
                tip = arm.tip(lengths)
                self.assertEqual(fk["cube"], ref.cube_of(tip, arm.d))
                mine = ref.fk_backbone(lengths, arm.sections)
                self.assertEqual(len(fk["backbone"]), 1 + 10 * arm.n)
                worst = max([worst, math.dist(fk["tip"], tip)] +
                            [math.dist(a, b) for a, b in zip(fk["backbone"], mine)])
                # the same configuration given by its lengths is the same id
                status, _, again = self.call(name, "POST", "fk", {"config": {"lengths": lengths}})
                self.assertEqual((status, again.get("id")), (200, config_id), again)
            self.assertLess(worst, 1e-9, name)

    def solvable(self, name, rng, options=None, tries=60, min_waypoints=3):
        """A plan request between two random configurations (goal as a point) whose exact answer has
        min_waypoints or more, and that answer."""
        arm = ARMS[name]
        for _ in range(tries):
            start = rng.randrange(arm.configurations)
            goal = arm.tip(arm.lengths(rng.randrange(arm.configurations)))
            req = {"start": {"id": start}, "goal": {"point": goal}, "options": dict(options or {}, refine="none")}
            ans = self.plan(name, req)
            if ans["status"] == "ok" and len(ans["waypoints"]) >= min_waypoints:
                return req, ans
        self.fail("no plan of %d waypoints found for %s in %d tries" % (min_waypoints, name, tries))

    def check_answer(self, name, req, ans, metric="angles"):
        """Waypoints of n sections, from the start asked to the goal's cube, tips as the model's, the cost the
        model's metric over them."""
        arm = ARMS[name]
        self.assertEqual(ans["status"], "ok", ans)
        h.validate(ans, "plan_response.json")
        path = [w["lengths"] for w in ans["waypoints"]]
        for w in ans["waypoints"]:
            self.assertEqual((len(w["lengths"]), len(w["arcs"])), (arm.n, arm.n))
            self.assertLess(math.dist(w["tip"], arm.tip(w["lengths"])), 1e-9)
        start, goal = req["start"], req["goal"]
        self.assertLengthsEqual(path[0], start["lengths"] if "lengths" in start else arm.lengths(start["id"]))
        goal_point = goal["point"] if "point" in goal else arm.tip(arm.lengths(goal["id"]))
        self.assertEqual(arm.cube(path[-1]), ref.cube_of(goal_point, arm.d))
        self.assertAlmostEqual(ans["cost"], ref.path_cost(path, arm.sections, metric), delta=1e-9 + 1e-9 * ans["cost"])
        return path

    def check_exact(self, name, ans):
        """A "none" answer: each waypoint the roadmap sample its id names, its tip in its cube of a cube path
        of adjacent cubes."""
        arm = ARMS[name]
        self.assertEqual(len(ans["waypoints"]), len(ans["cube_path"]))
        for w, cube in zip(ans["waypoints"], ans["cube_path"]):
            self.assertLengthsEqual(w["lengths"], arm.lengths(w["id"]))
            self.assertEqual(arm.cube(w["lengths"]), cube)
        for a, b in zip(ans["cube_path"], ans["cube_path"][1:]):
            self.assertEqual(cube_step(a, b), 1, (a, b))

    def test_plans_have_n_sections_and_cost_the_models_metric(self):
        rng = random.Random(5)
        for name, arm in ARMS.items():
            for metric, query in (("angles", 0), ("angles", 1), ("actuator", 0), ("actuator", 1)):
                with self.subTest(robot=name, metric=metric, query=query):
                    req, exact = self.solvable(name, rng, {"metric": metric})
                    if query:  # the same motion asked with the start's lengths and the goal's id
                        last = exact["waypoints"][-1]
                        req = dict(req, start={"lengths": arm.lengths(req["start"]["id"])}, goal={"id": last["id"]})
                        exact = self.plan(name, req)
                    self.check_answer(name, req, exact, metric)
                    self.check_exact(name, exact)
                    cubes = self.plan(name, dict(req, options={"metric": metric, "refine": "cubes"}))
                    self.check_answer(name, req, cubes, metric)
                    self.assertEqual([arm.cube(w["lengths"]) for w in cubes["waypoints"]], cubes["cube_path"])
                    auto = self.plan(name, dict(req, options={"metric": metric}))
                    self.check_answer(name, req, auto, metric)
                    # the default answer stops within 5% of a bound below the exact answer's cost (spec 12.6)
                    self.assertLessEqual(auto["cost"], 1.05 * exact["cost"] + 1e-9)

    def test_a_plan_around_a_sphere_is_clear_of_it(self):
        """A sphere on the unobstructed exact path's middle tip; the plans around it clear of it along their
        whole motion (the arcs sampled densely), and their costs the model's metric over their waypoints."""
        rng = random.Random(7)
        for name, arm in ARMS.items():
            with self.subTest(robot=name):
                for _ in range(30):
                    req, free = self.solvable(name, rng, min_waypoints=4)
                    path = [w["lengths"] for w in free["waypoints"]]
                    radius = 0.6 * arm.d
                    center = arm.tip(path[len(path) // 2])
                    goal_clear = math.dist(center, req["goal"]["point"]) - radius > 2 * arm.d
                    start_clear = ref.min_sphere_clearance(path[:1] * 2, arm.sections, center, radius) > 0.005
                    if not (goal_clear and start_clear):
                        continue
                    self.assertLess(ref.min_sphere_clearance(path, arm.sections, center, radius), 0)
                    blocked = dict(req, obstacles=[{"type": "sphere", "center": center, "radius": radius}])
                    exact = self.plan(name, blocked)
                    if exact["status"] != "ok" or not exact["stats"]["edges_rejected"]:
                        continue  # wanted: an answer whose layers were relaxed again around refused motions
                    self.check_exact(name, exact)
                    del blocked["options"]
                    auto = self.plan(name, blocked)
                    for ans in (exact, auto):
                        self.assertEqual(ans["status"], "ok", ans)
                        path = [w["lengths"] for w in ans["waypoints"]]
                        self.assertGreater(ref.min_sphere_clearance(path, arm.sections, center, radius), -1e-6)
                        self.check_answer(name, req, ans)
                    break
                else:
                    self.fail("no solvable query around a sphere for " + name)

    def test_a_trajectory_moves_3n_actuators_to_the_goal(self):
        rng = random.Random(9)
        limits = {"max_velocity": 0.05, "max_acceleration": 0.2, "dt": 0.02}
        for name, arm in ARMS.items():
            with self.subTest(robot=name):
                req, _ = self.solvable(name, rng)
                ans = self.plan(name, dict(req, options={"trajectory": limits}))
                self.check_answer(name, req, ans)
                traj = ans["trajectory"]
                self.assertEqual(traj["joint_names"], ref.joint_names(arm.n))
                self.assertEqual({len(p["lengths"]) for p in traj["points"]}, {3 * arm.n})
                first, last = traj["points"][0], traj["points"][-1]
                as_sections = [[last["lengths"][3 * i], last["lengths"][3 * i + 1]] for i in range(arm.n)]
                self.assertLengthsEqual(ans["waypoints"][-1]["lengths"], as_sections)
                self.assertEqual(arm.cube(as_sections), ref.cube_of(req["goal"]["point"], arm.d))
                start = [x for l1, l2 in arm.lengths(req["start"]["id"]) for x in (l1, l2, -(l1 + l2))]
                for a, b in zip(first["lengths"], start):
                    self.assertAlmostEqual(a, b, places=12)
                for p in traj["points"]:
                    self.assertLessEqual(max(abs(v) for v in p["velocities"]), limits["max_velocity"] * (1 + 1e-6))
                    for i in range(arm.n):
                        self.assertAlmostEqual(sum(p["lengths"][3 * i:3 * i + 3]), 0.0, places=12)
                self.assertLess(max(abs(v) for v in first["velocities"] + last["velocities"]), 1e-12)
                self.assertAlmostEqual(last["t"], traj["duration"], places=9)

    def assertRefused(self, name, endpoint, body, status, code, field):
        got, _, ans = self.call(name, "POST", endpoint, body)
        self.assertEqual((got, ans.get("error", {}).get("code")), (status, code), ans)
        self.assertIn(field, ans["error"]["message"])
        h.validate(ans, "error_response.json")

    def test_lengths_of_another_number_of_sections_are_refused_naming_the_field(self):
        for name, arm in ARMS.items():
            good = arm.lengths(arm.configurations // 3)
            for wrong in (good[:-1], good + [good[0]]):
                with self.subTest(robot=name, sections=len(wrong)):
                    self.assertRefused(name, "fk", {"config": {"lengths": wrong}}, 400, "invalid_field",
                                       "config.lengths")
                    self.assertRefused(name, "plan", {"start": {"lengths": wrong}, "goal": {"id": 0}}, 400,
                                       "invalid_field", "start.lengths")
                    self.assertRefused(name, "plan", {"start": {"id": 0}, "goal": {"lengths": wrong}}, 400,
                                       "invalid_field", "goal.lengths")

    def test_ids_beyond_a_robots_configurations_are_refused(self):
        largest = max(arm.configurations for arm in ARMS.values())
        for name, arm in ARMS.items():
            with self.subTest(robot=name):
                self.assertEqual(self.call(name, "POST", "fk", {"config": {"id": arm.configurations - 1}})[0], 200)
                for bad in [arm.configurations] + ([largest - 1] if largest - 1 >= arm.configurations else []):
                    self.assertRefused(name, "fk", {"config": {"id": bad}}, 422, "unknown_configuration", "config.id")
                    self.assertRefused(name, "plan", {"start": {"id": bad}, "goal": {"id": 0}}, 422,
                                       "unknown_configuration", "start.id")
                    self.assertRefused(name, "plan", {"start": {"id": 0}, "goal": {"id": bad}}, 422,
                                       "unknown_configuration", "goal.id")


if __name__ == "__main__":
    unittest.main()
