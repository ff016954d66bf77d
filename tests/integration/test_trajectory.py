"""Timed trajectories (docs/spec.md 10.4) through the real server on loopback."""
import json
import unittest


import harness as h


validate = h.validate


def flat(waypoint):
    return [x for section in waypoint["lengths"] for x in section]


class TrajectoryTest(h.ServerTestCase):
    SCRATCH = "trajectory"

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.request = h.path_query(cls.port, cls.summary)  # a query with a path of several waypoints

    def post(self, path, options):
        if path == "/v1/plan":  # a path of several waypoints: one per cube of the cube path
            options = dict(options or {}, refine="cubes")
        body = dict(self.request, options=options)
        validate(body, "plan_request.json")
        return h.request_json(self.port, "POST", path, body)

    def check_trajectory(self, answer, vmax, amax, dt):
        t = answer["trajectory"]
        self.assertEqual(t["joint_names"], ["s1.l1", "s1.l2", "s1.l3", "s2.l1", "s2.l2", "s2.l3", "s3.l1", "s3.l2", "s3.l3"])
        pts = t["points"]
        self.assertEqual(pts[0]["t"], 0)
        self.assertEqual(pts[0]["lengths"], flat(answer["waypoints"][0]))
        self.assertEqual(pts[-1]["lengths"], flat(answer["waypoints"][-1]))
        self.assertEqual(pts[-1]["t"], t["duration"])
        for p in (pts[0], pts[-1]):
            self.assertEqual(p["velocities"], [0.0] * 9)
        self.assertGreaterEqual(t["duration"], t["lower_bound_s"])
        slack = 1 + 1e-9
        for k, p in enumerate(pts):
            for s in range(3):
                self.assertAlmostEqual(p["lengths"][3 * s + 2], -(p["lengths"][3 * s] + p["lengths"][3 * s + 1]), places=15)
            for j in range(9):
                self.assertLessEqual(abs(p["velocities"][j]), vmax[j] * slack)
                self.assertLessEqual(abs(p["accelerations"][j]), amax[j] * slack)
            if k == 0:
                continue
            step = p["t"] - pts[k - 1]["t"]
            self.assertLessEqual(step, dt * slack)
            if k + 1 < len(pts):
                self.assertAlmostEqual(step, dt, places=9)
            for j in range(9):  # finite differences of the samples
                self.assertLessEqual(abs(p["lengths"][j] - pts[k - 1]["lengths"][j]) / step, vmax[j] * slack)

    def test_plan_and_ik_answers_carry_a_trajectory_within_the_limits(self):
        vmax = [0.01] * 6 + [0.02] * 3
        options = {"trajectory": {"max_velocity": vmax, "max_acceleration": 0.05, "dt": 0.02, "path_tolerance": 0.001}}
        for path, schema in (("/v1/plan", "plan_response.json"), ("/v1/ik", "ik_response.json")):
            status, _, ans = self.post(path, options)
            self.assertEqual(status, 200, ans)
            validate(ans, schema)
            self.check_trajectory(ans, vmax, [0.05] * 9, 0.02)
        status, _, plain = self.post("/v1/plan", None)
        self.assertNotIn("trajectory", plain)

    def test_bad_limits_are_400_naming_the_field(self):
        good = {"max_velocity": 0.01, "max_acceleration": 0.05}
        cases = [
            ({"max_velocity": 0}, "options.trajectory.max_velocity"),
            ({"max_velocity": -1}, "options.trajectory.max_velocity"),
            ({"max_velocity": [0.01] * 8}, "options.trajectory.max_velocity"),
            ({"max_acceleration": [0.05] * 8 + [0]}, "options.trajectory.max_acceleration[8]"),
            ({"dt": 0}, "options.trajectory.dt"),
            ({"dt": -0.5}, "options.trajectory.dt"),
            ({"path_tolerance": -0.001}, "options.trajectory.path_tolerance"),
        ]
        for patch, field in cases:
            status, _, body = h.request_json(self.port, "POST", "/v1/plan",
                                             dict(self.request, options={"trajectory": dict(good, **patch)}))
            self.assertEqual(status, 400, body)
            validate(body, "error_response.json")
            self.assertEqual(body["error"]["code"], "invalid_field")
            self.assertIn(field, body["error"]["message"])
        # NaN is not JSON: the body itself is refused.
        raw = json.dumps(dict(self.request, options={"trajectory": dict(good, dt=float("nan"))}))
        status, _, body = h.request_json(self.port, "POST", "/v1/plan", raw.encode())
        self.assertEqual((status, body["error"]["code"]), (400, "malformed_json"))
        # Too many points: named after dt, the knob that fixes it.
        status, _, body = h.request_json(self.port, "POST", "/v1/plan", dict(
            self.request, options={"trajectory": {"max_velocity": 1e-5, "max_acceleration": 1e-5, "dt": 0.0001}}))
        self.assertEqual(status, 400, body)
        self.assertEqual(body["error"]["code"], "too_many_points")
        self.assertIn("options.trajectory.dt", body["error"]["message"])


if __name__ == "__main__":
    unittest.main()
