"""The Python client on arms of 1 to 5 sections, no server: both forms of a robot description read into per-section
geometry, the discretization spread over the sections, ids as a mixed-radix number, typed answers of two and four
sections, and its kinematics against this file's own chain of 4x4 transforms (docs/spec.md 1)."""
import itertools
import math
import os
import sys
import unittest

CLIENT_SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                          "clients", "python", "src")
sys.path.insert(0, CLIENT_SRC)
import roadmap_client as rc  # noqa: E402

ELLIPSE = {"a": -0.5766, "b": 0.5789, "c": -0.5766, "d": 0.0, "e": 0.0, "f": 0.0007}
TWO = {"sections": [{"L": 0.12, "r": 0.011, "sigma": 0.01, "gamma": 0.3},
                    {"L": 0.2, "ellipse": {"f": 0.0009}}]}
FOUR = {"sections": [{"L": 0.09, "r": 0.012, "sigma": 0.004, "gamma": -0.7}, {"L": 0.13, "r": 0.01, "gamma": 1.1},
                     {"L": 0.16, "sigma": 0.02}, {"L": 0.07, "r": 0.009, "sigma": 0.003, "gamma": 0.4}]}


# ---- an independent chain: T_i = Rz(theta) Px(lambda) Ry(phi) Px(-lambda) Rz(-theta) Pz(sigma) Rz(gamma) ----

def matmul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def rz(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]


def ry(t):
    c, s = math.cos(t), math.sin(t)
    return [[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]]


def shift(x, y, z):
    return [[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]]


def arc_transform(L, r, l1, l2, xi):
    """The section's transform at arc fraction xi, from its lengths by docs/spec.md 1 (eq. 3)."""
    theta = math.atan2(math.sqrt(3) * l2, 2 * l1 - l2)
    phi = 2 * math.sqrt(l1 * l1 - l1 * l2 + l2 * l2) / (r * math.sqrt(3))
    if phi == 0:
        return shift(0, 0, L * xi)
    lam = L / phi
    t = rz(theta)
    for m in (shift(lam, 0, 0), ry(xi * phi), shift(-lam, 0, 0), rz(-theta)):
        t = matmul(t, m)
    return t


def chain(sections, lengths, per_section=10):
    """(backbone points, tip, tip z axis) of the chain, each section given as a dict with L, r, sigma, gamma."""
    base = [[1 if i == j else 0 for j in range(4)] for i in range(4)]
    points = [[0.0, 0.0, 0.0]]
    for s, (l1, l2) in zip(sections, lengths):
        for k in range(1, per_section + 1):
            t = matmul(base, arc_transform(s["L"], s["r"], l1, l2, k / per_section))
            points.append([t[i][3] for i in range(3)])
        base = matmul(matmul(matmul(base, arc_transform(s["L"], s["r"], l1, l2, 1.0)), shift(0, 0, s["sigma"])),
                      rz(s["gamma"]))
    return points, [base[i][3] for i in range(3)], [base[i][2] for i in range(3)]


def full(section):
    out = {"L": 0.15, "r": 0.0125, "sigma": 0.0, "gamma": 0.0}
    out.update({k: v for k, v in section.items() if k != "ellipse"})
    return out


class RobotFormsTest(unittest.TestCase):
    def test_the_legacy_form_is_three_identical_sections(self):
        legacy = {"L": 0.17, "r": 0.013, "sigma": 0.005, "gamma": 0.0524, "ellipse": {"a": -0.572, "f": 0.00089}}
        sections = rc.robot_sections(legacy)
        self.assertEqual(len(sections), 3)
        for s in sections:
            self.assertEqual((s.L, s.r, s.sigma, s.gamma), (0.17, 0.013, 0.005, 0.0524))
            self.assertEqual(s.ellipse, dict(ELLIPSE, a=-0.572, f=0.00089))
        self.assertEqual(rc.robot_sections({}), [rc.Section()] * 3)
        self.assertEqual(rc.robot_sections({"sections": [legacy] * 3}), sections)

    def test_the_sectioned_form_keeps_each_sections_geometry_and_the_defaults_of_what_it_omits(self):
        two = rc.robot_sections(TWO)
        self.assertEqual([(s.L, s.r, s.sigma, s.gamma) for s in two], [(0.12, 0.011, 0.01, 0.3), (0.2, 0.0125, 0.0, 0.0)])
        self.assertEqual(two[0].ellipse, ELLIPSE)
        self.assertEqual(two[1].ellipse, dict(ELLIPSE, f=0.0009))
        four = rc.robot_sections(FOUR)
        self.assertEqual([s.L for s in four], [0.09, 0.13, 0.16, 0.07])
        self.assertEqual([s.sigma for s in four], [0.004, 0.0, 0.02, 0.003])
        self.assertEqual(len(rc.robot_sections({"sections": [{}]})), 1)
        self.assertEqual(len(rc.robot_sections({"sections": [{}] * 5})), 5)

    def test_bad_descriptions_are_refused_naming_the_field(self):
        for key in ("L", "r", "sigma", "gamma", "ellipse"):
            mixed = dict(TWO, **{key: {} if key == "ellipse" else 0.1})
            with self.assertRaisesRegex(ValueError, "^%s: " % key):
                rc.robot_sections(mixed)
        for bad, field in (({"sections": []}, "sections"), ({"sections": [{}] * 6}, "sections"),
                           ({"sections": [{}, {"l": 0.1}]}, r"sections\[1\]\.l"),
                           ({"sections": [{"L": "long"}]}, r"sections\[0\]\.L"),
                           ({"sections": [{"ellipse": {"g": 1}}]}, r"sections\[0\]\.ellipse\.g"),
                           ({"L": float("nan")}, r"robot\.L")):
            with self.assertRaisesRegex(ValueError, field):
                rc.robot_sections(bad)

    def test_the_discretization_is_spread_over_the_sections(self):
        disc = {"samples_per_actuator": [8, 12, 10, 6], "length_min": -0.03, "cube_size": 0.02}
        per = rc.section_discretization(disc, 4)
        self.assertEqual([d["samples_per_actuator"] for d in per], [8, 12, 10, 6])
        self.assertEqual([d["length_min"] for d in per], [-0.03] * 4)
        self.assertEqual([d["length_max"] for d in per], [0.0392] * 4)
        with self.assertRaisesRegex(ValueError, "samples_per_actuator has 4 values for 2 sections"):
            rc.section_discretization(disc, 2)

    def test_ids_are_mixed_radix_with_section_one_most_significant(self):
        radices = [4, 7, 3, 5]
        for k, ordinals in enumerate(itertools.product(*(range(n) for n in radices))):
            self.assertEqual(rc.config_id(list(ordinals), radices), k)
            self.assertEqual(rc.config_ordinals(k, radices), list(ordinals))
        self.assertEqual(rc.config_id([1, 2, 3], [688] * 3), (1 * 688 + 2) * 688 + 3)
        for bad in (lambda: rc.config_id([4, 0, 0, 0], radices), lambda: rc.config_id([0, 0], radices),
                    lambda: rc.config_ordinals(4 * 7 * 3 * 5, radices)):
            with self.assertRaises(ValueError):
                bad()

    def test_joint_names_are_three_per_section(self):
        self.assertEqual(rc.joint_names(1), ["s1.l1", "s1.l2", "s1.l3"])
        self.assertEqual(rc.joint_names(4)[-4:], ["s3.l3", "s4.l1", "s4.l2", "s4.l3"])
        self.assertEqual(len(rc.joint_names(5)), 15)


class SectionedAnswersTest(unittest.TestCase):
    def test_a_roadmap_answer_of_four_sections(self):
        sections = [dict(full(s), ellipse=dict(ELLIPSE)) for s in FOUR["sections"]]
        raw = {"id": "x", "fingerprint": "0" * 16, "configurations": 8 * 9 * 7 * 6, "nonempty_cubes": 10, "cube_size": 0.02,
               "robot": {"sections": sections}, "bounding_box": {},
               "discretization": {"samples_per_actuator": [5, 6, 5, 4], "length_min": [-0.03] * 4,
                                  "length_max": [0.03, 0.04, 0.03, 0.02], "cube_size": 0.02},
               "samples_per_section": [8, 9, 7, 6]}
        info = rc.RoadmapInfo.from_json(raw)
        self.assertEqual([s.L for s in info.sections], [0.09, 0.13, 0.16, 0.07])
        self.assertEqual(info.samples_per_section, [8, 9, 7, 6])
        self.assertEqual([d["length_max"] for d in info.section_discretization()], [0.03, 0.04, 0.03, 0.02])
        legacy = rc.RoadmapInfo.from_json(dict(raw, robot=dict(full({}), ellipse=ELLIPSE), samples_per_section=688,
                                               discretization={"samples_per_actuator": 32, "length_min": -0.0392,
                                                               "length_max": 0.0392, "cube_size": 0.01}))
        self.assertEqual(legacy.samples_per_section, [688] * 3)
        self.assertEqual(len(legacy.section_discretization()), 3)

    def test_a_plan_answer_of_two_sections_with_its_trajectory(self):
        wp = {"id": None, "lengths": [[0.01, -0.02, 0.01], [0.0, 0.005, -0.005]],
              "arcs": [{"theta": 1.0, "phi": 0.5}, {"theta": -2.0, "phi": 0.1}], "tip": [0.0, 0.1, 0.3]}
        point = {"t": 0.0, "lengths": [0.01, -0.02, 0.01, 0.0, 0.005, -0.005], "velocities": [0.0] * 6,
                 "accelerations": [0.0] * 6}
        answer = rc.PlanAnswer.from_json({"status": "ok", "metric": "angles", "roadmap": "x", "stats": {}, "cost": 0.0,
                                          "waypoints": [wp], "trajectory": {"joint_names": rc.joint_names(2), "dt": 0.01,
                                                                            "duration": 0.0, "points": [point]}})
        self.assertEqual(len(answer.waypoints[0].lengths), 2)
        self.assertEqual(len(answer.waypoints[0].arcs), 2)
        self.assertEqual(answer.trajectory.sections, 2)
        self.assertEqual(len(answer.trajectory.points[0].lengths), 6)

    def test_configurations_by_lengths_hold_one_to_five_sections(self):
        self.assertEqual(rc.ConfigLengths([[0.01, 0.0]]).to_json(), {"lengths": [[0.01, 0.0]]})
        self.assertEqual(len(rc.ConfigLengths([[0.0, 0.0, 0.0]] * 5).to_json()["lengths"]), 5)
        for bad, field in (([], "lengths"), ([[0.0, 0.0]] * 6, "lengths"), ([[0.0, 0.0], [0.0]], "lengths[1]"),
                           ([[0.0, 0.0, 0.0, 0.0]], "lengths[0]"), ([[0.0, float("inf")]], "lengths[0][1]")):
            with self.assertRaises(rc.InvalidRequest) as e:
                rc.ConfigLengths(bad)
            self.assertEqual(e.exception.field, field)


class SectionKinematicsTest(unittest.TestCase):
    def check(self, robot, lengths):
        mine_points, mine_tip, mine_tangent = rc.backbone(rc.robot_sections(robot), lengths)
        points, tip, tangent = chain([full(s) for s in robot["sections"]], lengths)
        self.assertEqual(len(mine_points), 1 + 10 * len(lengths))
        worst = max(abs(a - b) for p, q in zip(mine_points + [mine_tip, mine_tangent], points + [tip, tangent])
                    for a, b in zip(p, q))
        self.assertLess(worst, 1e-12)
        return tip

    def test_two_and_four_sections_follow_the_chain_of_the_spec(self):
        self.check(TWO, [[0.012, -0.03], [0.02, 0.025]])
        self.check(FOUR, [[-0.01, 0.033], [0.0, 0.0], [0.025, 0.002], [-0.02, -0.015]])
        # Nearly straight sections: the series branch of the closed form.
        self.check(FOUR, [[1e-7, 0.0], [-0.03, 0.01], [2e-6, -1e-6], [0.001, 0.03]])

    def test_each_section_has_its_own_length(self):
        """A tip that a single L for every section would put elsewhere: the chain of four distinct lengths."""
        lengths = [[0.0, 0.0]] * 4
        tip = self.check(FOUR, lengths)
        straight = sum(s.get("L", 0.15) + s.get("sigma", 0.0) for s in FOUR["sections"])
        self.assertAlmostEqual(tip[2], straight, places=12)

    def test_the_lengths_must_match_the_sections(self):
        with self.assertRaisesRegex(ValueError, "lengths has 3 sections, the robot 2"):
            rc.backbone(rc.robot_sections(TWO), [[0.0, 0.0]] * 3)


if __name__ == "__main__":
    unittest.main()
