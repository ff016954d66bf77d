"""The command-line tools: flags, robot descriptions, error messages and exit codes."""
import json
import os
import subprocess
import unittest

import harness as h


def run(*args, stdin=None):
    return subprocess.run(list(args), input=stdin, capture_output=True, text=True)


class CliTest(unittest.TestCase):
    def test_builder_reads_a_robot_description(self):
        store = h.fresh_dir("cli-robot")
        robot = os.path.join(store, "robot.json")
        json.dump({"L": 0.1, "sigma": 0.01}, open(robot, "w"))
        out = run(h.BUILD, "--out", os.path.join(store, "s"), "--robot", robot, "--samples", "8", "--cube", "0.05",
                  "--json")
        self.assertEqual(out.returncode, 0, out.stderr)
        summary = json.loads(out.stdout)
        # Three sections of 0.1 m, each followed by a 0.01 m joint: the tip stays within 0.33 m of the
        # base, and the default robot (L = 0.15) would reach beyond that.
        reach = max(abs(v) for v in summary["bbox_max"] + summary["bbox_min"])
        self.assertLessEqual(reach, 0.33 + 1e-9)
        self.assertGreater(reach, 0.2)
        code, info = h.query_cli(os.path.join(store, "s"), "roadmap", {})
        self.assertEqual(info["robot"]["L"], 0.1)
        self.assertEqual(info["robot"]["sigma"], 0.01)
        # Same robot again with --if-missing: nothing is rebuilt.
        again = run(h.BUILD, "--out", os.path.join(store, "s"), "--robot", robot, "--samples", "8", "--cube", "0.05",
                    "--if-missing", "--json")
        self.assertEqual(json.loads(again.stdout)["id"], summary["id"])
        self.assertIn("not rebuilding", again.stderr)

    def test_bad_arguments_are_named(self):
        store = h.fresh_dir("cli-bad")
        bad = os.path.join(store, "bad.json")
        json.dump({"L": 0.1, "radius": 3}, open(bad, "w"))
        out = run(h.BUILD, "--out", store, "--robot", bad)
        self.assertEqual(out.returncode, 2)
        self.assertIn("unknown field 'radius'", out.stderr)
        out = run(h.BUILD, "--out", store, "--samples", "x")
        self.assertEqual(out.returncode, 2)
        self.assertIn("--samples must be an integer", out.stderr)
        out = run(h.BUILD, "--out", store, "--cube", "nan")
        self.assertEqual(out.returncode, 2)
        self.assertIn("--cube", out.stderr)
        out = run(h.BUILD, "--frobnicate")
        self.assertEqual(out.returncode, 2)
        self.assertIn("not expected: --frobnicate", out.stderr)
        self.assertIn("usage: roadmap-build", out.stderr)
        out = run(h.SERVER, "--data", os.path.join(store, "nothing-here"), "--port", "0")
        self.assertEqual(out.returncode, 1)
        self.assertIn("nothing-here", out.stderr)

    def test_the_deployment_exits_when_its_server_cannot_start(self):
        # scripts/serve.sh must not outlive its roadmap-server: a container whose server failed exits and
        # is replaced at once, instead of waiting for its health check.
        import deployment
        empty = h.fresh_dir("serve-empty")
        env = dict(os.environ, BUILD=h.BIN, DATA=empty, PORT=str(deployment.free_port()))
        out = subprocess.run([deployment.SERVE], env=env, capture_output=True, text=True, timeout=30)
        self.assertEqual(out.returncode, 1, out.stderr)
        self.assertIn("exited on its own", out.stderr)

    def test_query_tool_answers_like_the_server(self):
        store = h.fresh_dir("cli-query")
        h.build_roadmap(store, samples=8)
        code, ans = h.query_cli(store, "plan", {"start": {"id": 5}, "goal": {"id": 900}})
        self.assertEqual((code, ans["status"]), (0, "ok"))
        out = run(h.QUERY, "--data", store, "--no-verify", stdin='{"start": ')
        self.assertEqual(out.returncode, 1)
        self.assertEqual(json.loads(out.stdout)["error"]["code"], "malformed_json")
        out = run(h.QUERY, "--data", store, "--endpoint", "teleport")
        self.assertEqual(out.returncode, 2)

    def test_bench_sends_its_cases_as_batches(self):
        store = h.fresh_dir("cli-bench")
        h.build_roadmap(store, samples=8)
        bench = os.path.join(h.BIN, "bench", "roadmap-bench")
        server = h.Server(store)
        try:
            runs = {}
            # The in-process run is the exact planner: the HTTP runs ask for it too ("none").
            for label, extra in (("local", []), ("single", ["--server", "127.0.0.1:%d" % server.port, "--mode", "none"]),
                                 ("batch", ["--server", "127.0.0.1:%d" % server.port, "--batch", "4", "--mode", "none"])):
                path = os.path.join(store, label + ".json")
                out = run(bench, "--data", store, "--cases", "10", "--no-ik", "--json", path, *extra)
                self.assertEqual(out.returncode, 0, out.stderr)
                runs[label] = json.load(open(path))
        finally:
            server.stop()
        self.assertEqual(runs["batch"]["transport"], "http-batch")
        self.assertRegex(server.log_text(), r"POST /v1/plan/batch 200")
        for name in ("no_obstacles", "obstacles"):
            want = [(c["alg_status"], c.get("configs")) for c in runs["local"]["sets"][name]["per_case"]]
            for label in ("single", "batch"):
                got = [(c["alg_status"], c.get("configs")) for c in runs[label]["sets"][name]["per_case"]]
                self.assertEqual(got, want, label)


if __name__ == "__main__":
    unittest.main(verbosity=2)
