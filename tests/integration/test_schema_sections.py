"""The schemas on arms of 1 to 5 sections, no server: robot descriptions in both forms (and the examples of
docs/fleet.md and docs/http.md) against schema/robot.schema.json; answers and requests of two and four sections
against schema/http/ as the tests read it (draft 07) and as the OpenAPI document of scripts/openapi.py holds it
(draft 2020-12); every entry per section counted alike, and the legacy form refused beside `sections`."""
import copy
import glob
import json
import os
import re
import sys
import unittest

import jsonschema

import harness as h

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import openapi  # noqa: E402

STATS = ("layers", "configs", "purged", "relaxations", "cube_searches", "cubes_blocked", "time_ms", "edges_checked",
         "edges_rejected")
ELLIPSE = {"a": -0.5766, "b": 0.5789, "c": -0.5766, "d": 0.0, "e": 0.0, "f": 0.0007}


def names(n):
    return ["s%d.l%d" % (i, j) for i in range(1, n + 1) for j in (1, 2, 3)]


def section(L):
    return {"L": L, "r": 0.0125, "sigma": 0.01, "gamma": 0.2, "ellipse": dict(ELLIPSE)}


def fk_answer(n):
    return {"id": 5, "lengths": [[0.01, -0.02, 0.01]] * n, "arcs": [{"theta": 0.5, "phi": 1.0}] * n,
            "tip": [0.0, 0.1, 0.2], "cube": [0, 5, 10], "backbone": [[0.0, 0.0, 0.0]] * (1 + 10 * n),
            "tip_frame": {"tangent": [0, 0, 1], "normal": [1, 0, 0], "binormal": [0, 1, 0]}, "roadmap": "r"}


def roadmap_answer(robot, disc, samples):
    return {"id": "r", "fingerprint": "0123456789abcdef", "format_version": 1, "robot": robot, "discretization": disc,
            "samples_per_section": samples, "configurations": 100, "cube_size": 0.02,
            "bounding_box": {"min": [-1, -1, -1], "max": [1, 1, 1]}, "grid": {"origin": [0, 0, 0], "dims": [1, 1, 1]},
            "nonempty_cubes": 1, "shards": [{"file": "f", "cubes": [0, 1], "ids": 1, "bytes": 1, "checksum": "0"}],
            "created_at": "", "completed_at": "", "build_seconds": 0}


def plan_answer(n, joints=None, per_point=None):
    point = {"t": 0.0, "lengths": [0.0] * (per_point or 3 * n), "velocities": [0.0] * (per_point or 3 * n),
             "accelerations": [0.0] * (per_point or 3 * n)}
    wp = {k: v for k, v in fk_answer(n).items() if k in ("id", "lengths", "arcs", "tip")}
    return {"status": "ok", "metric": "angles", "cost": 0.0, "optimal": True, "cube_path": [[0, 5, 10]], "waypoints": [wp],
            "start": {}, "roadmap": "r", "stats": dict({k: 0 for k in STATS}, min_clearance=None),
            "trajectory": {"joint_names": joints or names(n), "dt": 0.01, "duration": 0.0, "points": [point],
                           "lower_bound_s": 0.0, "path_tolerance": 0.0005, "corners_reduced": 0, "clear": True,
                           "min_clearance": None, "compute_ms": 0.1}}


class RobotSchemaTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(os.path.join(SOURCE, "schema", "robot.schema.json")) as f:
            cls.validator = jsonschema.Draft7Validator(json.load(f))

    def errors(self, d):
        return [e.message for e in self.validator.iter_errors(d)]

    def test_the_docs_descriptions_follow_the_schema_in_both_forms(self):
        found = []
        for doc in ("fleet.md", "http.md"):
            with open(os.path.join(SOURCE, "docs", doc)) as f:
                found += [json.loads(b) for b in re.findall(r"```json\n(.*?)```", f.read(), re.S)]
        counts = sorted(len(d["sections"]) for d in found if "sections" in d)
        self.assertEqual(counts, [2, 4])
        self.assertTrue(any("L" in d for d in found))
        for d in found:
            self.assertEqual(self.errors(d), [], d)

    def test_sections_and_their_discretization_arrays(self):
        for n in range(1, 6):
            d = {"sections": [{"L": 0.1 + 0.01 * i} for i in range(n)],
                 "discretization": {"samples_per_actuator": [8] * n, "length_min": -0.03, "length_max": [0.03] * n}}
            self.assertEqual(self.errors(d), [], n)
            for key in ("samples_per_actuator", "length_max"):
                for wrong in (n - 1, n + 1):
                    if 1 <= wrong <= 5:
                        bad = copy.deepcopy(d)
                        bad["discretization"][key] = bad["discretization"][key][:1] * wrong
                        self.assertTrue(self.errors(bad), (n, key, wrong))
        self.assertEqual(self.errors({"sections": [{}]}), [])

    def test_what_the_builder_refuses_the_schema_refuses(self):
        for key, value in (("L", 0.1), ("r", 0.01), ("sigma", 0.0), ("gamma", 0.0), ("ellipse", {})):
            self.assertTrue(self.errors({"sections": [{}, {}], key: value}), key)
        for bad in ({"sections": []}, {"sections": [{}] * 6}, {"sections": [{"L": 0.1, "length": 1}]},
                    {"sections": [{"L": 6}]}, {"sections": [{"ellipse": {"g": 0}}]}, {"sections": {"L": 0.1}},
                    {"sections": [{}], "discretization": {"samples_per_actuator": [1]}},
                    {"L": 0.1, "discretization": {"samples_per_actuator": [8, 8]}},
                    {"sections": [{}, {}], "discretization": {"cube_size": [0.01, 0.01]}}):
            self.assertTrue(self.errors(bad), bad)


class HttpSchemaTest(unittest.TestCase):
    """Each instance is checked twice: against the files (draft 07) and against the OpenAPI document's copies."""

    @classmethod
    def setUpClass(cls):
        cls.doc = openapi.build(h.SCHEMAS)
        cls.store = {}
        for path in glob.glob(os.path.join(h.SCHEMAS, "*.json")):
            with open(path) as f:
                s = json.load(f)
            cls.store[s["$id"]] = s

    def valid(self, instance, name, pointer=""):
        """The messages of both validations of `instance` against schema `name` (at `pointer`, if given)."""
        ref = {"$ref": name + "#" + pointer}
        resolver = jsonschema.RefResolver(base_uri="", referrer=ref, store=self.store)
        errors = ["draft 07: " + e.message for e in jsonschema.Draft7Validator(ref, resolver=resolver).iter_errors(instance)]
        ref = {"$ref": "#/components/schemas/" + name[:-len(".json")] + pointer}
        resolver = jsonschema.RefResolver(base_uri="", referrer=self.doc)
        return errors + ["2020-12: " + e.message for e in
                         jsonschema.Draft202012Validator(ref, resolver=resolver).iter_errors(instance)]

    def assertValid(self, instance, name, pointer=""):
        self.assertEqual(self.valid(instance, name, pointer), [])

    def assertRefused(self, instance, name, pointer=""):
        errors = self.valid(instance, name, pointer)
        for dialect in ("draft 07", "2020-12"):
            self.assertTrue([e for e in errors if e.startswith(dialect)], (dialect, instance))

    def test_fk_answers_of_one_to_five_sections(self):
        for n in range(1, 6):
            self.assertValid(fk_answer(n), "fk_response.json")
        for key, wrong in (("arcs", [{"theta": 0.0, "phi": 0.0}] * 3), ("backbone", [[0.0, 0.0, 0.0]] * 31),
                           ("lengths", [[0.0, 0.0, 0.0]] * 3)):
            self.assertRefused(dict(fk_answer(2), **{key: wrong}), "fk_response.json")
        self.assertRefused(dict(fk_answer(1), lengths=[], arcs=[], backbone=[[0.0, 0.0, 0.0]]), "fk_response.json")
        six = fk_answer(5)
        six.update(lengths=six["lengths"] * 2, arcs=six["arcs"] * 2)
        self.assertRefused(six, "fk_response.json")

    def test_plan_answers_and_trajectories_of_two_and_four_sections(self):
        self.assertValid(plan_answer(2), "plan_response.json")
        self.assertValid(plan_answer(4), "plan_response.json")
        self.assertValid(plan_answer(3), "plan_response.json")
        self.assertRefused(plan_answer(2, per_point=9), "plan_response.json")
        self.assertRefused(plan_answer(2, joints=names(3)), "plan_response.json")
        self.assertRefused(plan_answer(2, joints=["s2.l1", "s2.l2", "s2.l3", "s1.l1", "s1.l2", "s1.l3"]),
                           "plan_response.json")
        wrong = plan_answer(4)
        wrong["waypoints"][0]["arcs"] = wrong["waypoints"][0]["arcs"][:3]
        self.assertRefused(wrong, "plan_response.json")

    def test_roadmap_answers_in_both_forms(self):
        legacy = dict(section(0.15), sigma=0.0, gamma=0.0)
        scalar = {"samples_per_actuator": 32, "length_min": -0.0392, "length_max": 0.0392, "cube_size": 0.01}
        self.assertValid(roadmap_answer(legacy, scalar, 688), "roadmap_response.json")
        two = {"sections": [section(0.1), section(0.2)]}
        arrays = {"samples_per_actuator": [8, 10], "length_min": [-0.03, -0.04], "length_max": [0.03, 0.04],
                  "cube_size": 0.02}
        self.assertValid(roadmap_answer(two, arrays, [40, 62]), "roadmap_response.json")
        four = {"sections": [section(0.1), section(0.12), section(0.14), section(0.08)]}
        arrays4 = {k: (v * 2 if isinstance(v, list) else v) for k, v in arrays.items()}
        self.assertValid(roadmap_answer(four, arrays4, [40, 62, 40, 62]), "roadmap_response.json")
        self.assertRefused(roadmap_answer(four, arrays, [40, 62, 40, 62]), "roadmap_response.json")
        self.assertRefused(roadmap_answer(two, arrays, [40, 62, 40]), "roadmap_response.json")
        self.assertRefused(roadmap_answer(dict(two, L=0.1), arrays, [40, 62]), "roadmap_response.json")
        self.assertRefused(roadmap_answer({"sections": [dict(section(0.1), L=None)]}, scalar, 40), "roadmap_response.json")
        self.assertRefused(roadmap_answer(legacy, arrays, 688), "roadmap_response.json")
        self.assertRefused(roadmap_answer({"sections": [section(0.1)] * 6}, scalar, 40), "roadmap_response.json")

    def test_requests_of_one_to_five_sections(self):
        for n in range(1, 6):
            body = {"start": {"lengths": [[0.01, 0.0]] * n}, "goal": {"point": [0.1, 0.0, 0.2]},
                    "options": {"trajectory": {"max_velocity": [0.02] * (3 * n), "max_acceleration": 0.05}}}
            self.assertValid(body, "plan_request.json")
            self.assertValid({"config": {"lengths": [[0.0, 0.0, 0.0]] * n}}, "fk_request.json")
        self.assertRefused({"config": {"lengths": [[0.0, 0.0]] * 6}}, "fk_request.json")
        self.assertRefused({"config": {"lengths": []}}, "fk_request.json")
        self.assertRefused([0.02] * 7, "trajectory.json", "/definitions/limit")
        self.assertValid([0.02] * 12, "trajectory.json", "/definitions/limit")


if __name__ == "__main__":
    unittest.main()
