"""roadmap-query and roadmap-server answer every engine endpoint alike: the same body, byte for byte apart
from timing fields, and an exit status that matches the HTTP status (0 for 200, 1 for an error body whose
code maps to that status), on a sound store and on a damaged one."""
import json
import os
import re
import shutil
import subprocess
import unittest

import harness as h

TIMING = ("time_ms", "refine_ms", "compute_ms")
TIMING_RE = re.compile(rb'"(%s)":[^,}\]]+' % b"|".join(t.encode() for t in TIMING))

# The HTTP status of each error code (docs/http.md, server/http_status.cpp).
STATUS = {"malformed_json": 400, "unknown_field": 400, "invalid_field": 400, "missing_field": 400,
          "too_many_points": 400, "batch_too_large": 400, "unknown_configuration": 422,
          "configuration_not_on_robot": 422, "start_configuration_required": 422, "deadline_exceeded": 504,
          "store_damaged": 500, "internal": 500, "robot_not_found": 404, "robot_unready": 503}

PATHS = {"plan": ("POST", "/v1/plan"), "ik": ("POST", "/v1/ik"), "fk": ("POST", "/v1/fk"),
         "roadmap": ("GET", "/v1/roadmap"), "batch": ("POST", "/v1/plan/batch"),
         "reach": ("POST", "/v1/reach")}


def without_timing(value):
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if k not in TIMING}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


class ParityTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        root = h.fresh_dir("parity")
        cls.store = os.path.join(root, "sound")
        cls.summary = h.build_roadmap(cls.store, samples=8)
        cls.n = cls.summary["configurations"]
        cls.damaged = os.path.join(root, "damaged")
        shutil.copytree(cls.store, cls.damaged)
        for path in h.shard_files(cls.damaged):
            h.overwrite_ids(path)
        cls.servers = {}
        cls.servers["sound"] = h.Server(cls.store)
        try:
            cls.servers["damaged"] = h.Server(cls.damaged, "--no-verify")  # found damaged while answering
        except Exception:
            cls.servers["sound"].stop()
            raise

    @classmethod
    def tearDownClass(cls):
        for s in cls.servers.values():
            s.stop()

    def both(self, endpoint, body, store="sound", robot=None):
        """The answer of the server and of the tool to the same request body (bytes or a JSON value); with a
        robot, of its route /v1/robots/ROBOT/... and of roadmap-query --robot ROBOT."""
        raw = body if isinstance(body, bytes) else json.dumps(body).encode()
        method, path = PATHS[endpoint]
        if robot is not None:
            path = "/v1/robots/%s%s" % (robot, path[len("/v1"):])
        status, _, http_body = h.request(self.servers[store].port, method, path, raw if method == "POST" else None)
        data = self.store if store == "sound" else self.damaged
        tool = subprocess.run([h.QUERY, "--data", data, "--endpoint", endpoint, "--no-verify"] +
                              (["--robot", robot] if robot is not None else []), input=raw,
                              capture_output=True, timeout=120)
        return status, http_body, tool

    def assertSame(self, endpoint, body, store="sound", code=None, robot=None):
        status, http_body, tool = self.both(endpoint, body, store, robot)
        self.assertTrue(tool.stdout.endswith(b"\n"), (endpoint, body, tool.stderr))
        tool_body = tool.stdout[:-1]
        try:
            tool_answer = json.loads(tool_body)
        except ValueError:
            self.fail("roadmap-query gave no JSON answer for %s %r: %r" % (endpoint, body, tool.stderr))
        http_answer = json.loads(http_body)
        self.assertEqual(without_timing(tool_answer), without_timing(http_answer), (endpoint, body))
        self.assertEqual(TIMING_RE.sub(rb'"\1":T', tool_body), TIMING_RE.sub(rb'"\1":T', http_body), (endpoint, body))
        if status == 200:
            self.assertEqual(tool.returncode, 0, (endpoint, body, tool.stderr))
            self.assertNotIn("error", http_answer)
        else:
            self.assertEqual(tool.returncode, 1, (endpoint, body, tool.stderr))
            got = http_answer["error"]["code"]
            self.assertEqual(STATUS[got], status, (endpoint, body, http_answer))
        if code is not None:
            self.assertEqual(http_answer.get("error", {}).get("code"), code, (endpoint, body, http_answer))
        return http_answer

    def test_good_requests(self):
        self.assertSame("roadmap", b"")
        self.assertIn("backbone", self.assertSame("fk", {"config": {"id": 5}}))
        ans = self.assertSame("plan", {"start": {"id": 5}, "goal": {"id": 900}})
        self.assertEqual(ans["status"], "ok")
        self.assertSame("plan", {"start": {"id": 5}, "goal": {"id": 900}, "options": {"refine": "none"}})
        self.assertIn("waypoints", self.assertSame("ik", {"start": {"id": 5}, "goal": {"id": 900}}))

    def test_directions(self):
        fk = self.assertSame("fk", {"config": {"id": 900}})
        goal = {"point": fk["tip"], "direction": fk["tip_frame"]["tangent"], "tolerance_deg": 15}
        for refine in ("none", "cubes", "free"):
            ans = self.assertSame("plan", {"start": {"id": 5}, "goal": goal, "options": {"refine": refine}})
            self.assertEqual(ans["status"], "ok")
            self.assertLessEqual(ans["direction_error_deg"], 15)
        self.assertIn("tip_direction", self.assertSame("ik", {"start": {"id": 5}, "goal": goal}))
        self.assertSame("batch", {"queries": [{"start": {"id": 5}, "goal": goal}, {"start": {"id": 5}, "goal": {"id": 900}}]})
        self.assertSame("plan", {"start": {"id": 5}, "goal": dict(goal, direction=[0, 0, 0])}, code="invalid_field")
        self.assertSame("plan", {"start": {"id": 5}, "goal": dict(goal, tolerance_deg=0)}, code="invalid_field")
        ans = self.assertSame("reach", {"point": fk["tip"], "bins": 32})
        self.assertGreater(ans["configs"], 0)
        self.assertEqual(sum(ans["histogram"]["counts"]), ans["configs"])
        self.assertSame("reach", {"point": [5, 5, 5]})
        self.assertSame("reach", {"point": [0, 0, 0.3], "bins": 0}, code="invalid_field")
        self.assertSame("reach", {"bins": 3}, code="missing_field")
        self.assertSame("reach", {"point": [0, 0, 0.3], "x": 1}, code="unknown_field")
        self.assertSame("reach", {"point": [0, 0, 0.3]}, store="damaged", code="store_damaged")

    def test_trajectories(self):
        traj = {"trajectory": {"max_velocity": 0.05, "max_acceleration": 0.05, "dt": 0.05, "path_tolerance": 0.001}}
        ans = self.assertSame("plan", {"start": {"id": 5}, "goal": {"id": 900}, "options": traj})
        self.assertIn("trajectory", ans)
        self.assertIn("compute_ms", ans["trajectory"])
        ans = self.assertSame("ik", {"start": {"id": 5}, "goal": {"id": 900}, "options": traj})
        self.assertIn("trajectory", ans)
        few = {"trajectory": dict(traj["trajectory"], dt=1e-4)}
        self.assertSame("plan", {"start": {"id": 5}, "goal": {"id": 900}, "options": few}, code="too_many_points")

    def test_bad_requests(self):
        for endpoint in ("plan", "ik", "fk", "batch"):
            self.assertSame(endpoint, b'{"start": ', code="malformed_json")
            self.assertSame(endpoint, b"", code="malformed_json")
        self.assertSame("plan", {"start": {"id": 5}, "goal": {"id": 900}, "teleport": 1}, code="unknown_field")
        self.assertSame("ik", {"start": {"id": 5}, "goal": {"id": 900}, "teleport": 1}, code="unknown_field")
        self.assertSame("fk", {"config": {"id": 5}, "teleport": 1}, code="unknown_field")
        self.assertSame("batch", {"queries": [{}], "x": 1}, code="unknown_field")
        self.assertSame("plan", {"start": {"id": self.n + 5}, "goal": {"id": 900}}, code="unknown_configuration")
        self.assertSame("fk", {"config": {"id": self.n}}, code="unknown_configuration")
        self.assertSame("ik", {"start": {"point": [0.1, 0.1, 0.3]}, "goal": {"id": 900}},
                        code="start_configuration_required")
        self.assertSame("batch", {"queries": []}, code="invalid_field")
        self.assertSame("batch", {"queries": [{"start": {"id": 1}, "goal": {"id": 2}}] * 65}, code="batch_too_large")

    def test_batches(self):
        queries = [{"start": {"id": 5}, "goal": {"id": 900}},
                   {"start": {"id": 1.0}, "goal": {"id": 2}},                 # its own invalid_field
                   {"start": {"id": self.n}, "goal": {"id": 2}},              # its own unknown_configuration
                   "not a query",
                   {"start": {"id": 7}, "goal": {"id": 1200}, "options": {"metric": "angles"}}]
        ans = self.assertSame("batch", {"queries": queries, "options": {"metric": "actuator"}})
        codes = [r.get("error", {}).get("code") for r in ans["results"]]
        self.assertEqual(codes, [None, "invalid_field", "unknown_configuration", "invalid_field", None])
        self.assertEqual(ans["results"][4]["metric"], "angles")
        traj = {"trajectory": {"max_velocity": 0.05, "max_acceleration": 0.05, "dt": 0.05}}
        self.assertSame("batch", {"queries": queries[:1], "options": traj})

    def test_robot_routes_and_the_robot_flag(self):
        self.assertSame("roadmap", b"", robot="default")
        self.assertSame("fk", {"config": {"id": 5}}, robot="default")
        self.assertEqual(self.assertSame("plan", {"start": {"id": 5}, "goal": {"id": 900}}, robot="default")["status"], "ok")
        self.assertSame("ik", {"start": {"id": 5}, "goal": {"id": 900}}, robot="default")
        self.assertSame("reach", {"point": [0, 0, 0.3]}, robot="default")
        self.assertSame("batch", {"queries": [{"start": {"id": 5}, "goal": {"id": 900}}, "x"]}, robot="default")
        self.assertSame("plan", b'{"start": ', robot="default", code="malformed_json")
        ans = self.assertSame("fk", {"config": {"id": 5}}, robot="nobody", code="robot_not_found")
        self.assertIn("nobody", ans["error"]["message"])
        ans = self.assertSame("plan", {"start": {"id": 5}, "goal": {"id": 900}}, robot="No-Body", code="robot_not_found")
        self.assertNotIn("No-Body", ans["error"]["message"])
        self.assertSame("plan", {"start": {"id": 37}, "goal": {"id": 3000}}, store="damaged", robot="default",
                        code="store_damaged")

    def test_a_damaged_store_is_the_same_json_error(self):
        ans = self.assertSame("plan", {"start": {"id": 37}, "goal": {"id": 3000}}, store="damaged", code="store_damaged")
        self.assertIn("beyond the roadmap's", ans["error"]["message"])
        ans = self.assertSame("batch", {"queries": [{"start": {"id": 37}, "goal": {"id": 3000}}]}, store="damaged")
        self.assertEqual(ans["results"][0]["error"]["code"], "store_damaged")
        self.assertSame("roadmap", b"", store="damaged")


if __name__ == "__main__":
    unittest.main(verbosity=2)
