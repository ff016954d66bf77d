"""Limits and recovery under hostile clients: batches, trajectories, disconnects, ranges, the store and the catalog.

Each test is one promise of docs/deployment.md ("Under attack"), on the bare server and, where nginx is
part of the answer, on the default deployment (scripts/serve.sh). Every test is bounded in time.
"""
import glob
import json
import os
import socket
import sqlite3
import subprocess
import threading
import time
import unittest

import deployment as d
import harness as h

# Exact queries ("none"): about half a second each on one thread on the slow store (as in test_hostile.py).
SLOW = [{"start": {"point": [0.3, 0.0, 0.0]}, "goal": {"point": [-0.3, 0.0, 0.0]}, "options": {"refine": "none"}},
        {"start": {"point": [0.0, 0.3, 0.1]}, "goal": {"point": [0.0, -0.3, 0.1]}, "options": {"refine": "none"}}]
TRAJECTORY = {"max_velocity": 0.05, "max_acceleration": 0.5}
WEB = os.path.join(d.ROOT, "web")


def timed(fn, *args, **kw):
    start = time.monotonic()
    out = fn(*args, **kw)
    return out, time.monotonic() - start


def send_and_close(port, body, path="/v1/plan"):
    """A client that sends a whole request and goes away without reading the answer."""
    with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
        s.sendall(d.post(path, json.dumps(body), connection=b"close"))
        time.sleep(0.05)


class BareServerTest(h.ServerTestCase):
    """One bare roadmap-server on a small store, for the limits the server enforces itself."""

    SCRATCH = "limits"

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.request = h.path_query(cls.port, cls.summary)  # several waypoints (one per cube with "cubes")

    def setUp(self):
        self.assertIsNone(self.server.proc.poll(), "the server died in an earlier test")

    # Limits too small to mean a motion are a 400 naming the field, never a 500.
    def test_tiny_trajectory_limits_are_400s_naming_the_field(self):
        cases = [({"path_tolerance": 1e-20}, "options.trajectory.path_tolerance"),
                 ({"max_acceleration": 1e-20}, "options.trajectory.max_acceleration"),
                 ({"max_velocity": 1e-200}, "options.trajectory.max_velocity"),
                 ({"max_velocity": 5e-324}, "options.trajectory.max_velocity"),
                 ({"max_velocity": [0.05] * 8 + [1e-9]}, "options.trajectory.max_velocity[8]")]
        for path in ("/v1/plan", "/v1/ik"):
            for change, field in cases:
                body = dict(self.request, options={"trajectory": dict(TRAJECTORY, **change)})
                status, _, ans = h.request_json(self.port, "POST", path, body)
                self.assertEqual((status, ans["error"]["code"]), (400, "invalid_field"), (path, change, ans))
                self.assertIn(field, ans["error"]["message"])
        # At the smallest accepted limits: an answer or too_many_points, never a 500.
        for change in ({"max_velocity": 1e-6, "dt": 10}, {"max_acceleration": 1e-6, "dt": 10},
                       {"path_tolerance": 1e-9}, {"path_tolerance": 1e-9, "max_velocity": 1e-6, "dt": 10}):
            body = dict(self.request, options={"trajectory": dict(TRAJECTORY, **change)})
            for path in ("/v1/plan", "/v1/ik"):
                status, _, ans = h.request_json(self.port, "POST", path, body)
                self.assertIn(status, (200, 400), (path, change, ans))
                if status == 400:
                    self.assertEqual(ans["error"]["code"], "too_many_points", ans)

    # The point limit is checked before the trajectory's collision check, and the deadline
    # holds for every stage: IK with 200 ms, 63 capsules and a 100,000-point cloud.
    def test_trajectory_step_answers_near_the_deadline(self):
        capsules = [{"type": "capsule", "a": [0.02 * (k % 9) - 0.08, 0.02 * (k // 9) - 0.07, 0.45],
                     "b": [0.02 * (k % 9) - 0.08, 0.02 * (k // 9) - 0.07, 0.5], "radius": 0.004} for k in range(63)]
        cloud = {"type": "points", "points": h.sphere_cloud([0.0, 0.0, 0.6], 0.05, 100000, digits=5),
                 "radius": 0.001}
        body = dict(start={"id": 1000}, goal={"point": [0.05, 0.05, 0.3]}, obstacles=capsules + [cloud],
                    options={"timeout_ms": 200, "trajectory": {"max_velocity": 0.01, "max_acceleration": 0.05,
                                                               "dt": 0.001}})
        encoded = json.dumps(body).encode()  # the client's own encoding is not the server's time
        (status, _, ans), seconds = timed(h.request_json, self.port, "POST", "/v1/ik", encoded, timeout=60)
        self.assertIn(status, (200, 400, 504), ans)
        # The deadline counts from the request's arrival: reading the 3 MB body spends from it too.
        self.assertLess(seconds, 3.0, "IK with a 200 ms deadline took %.1f s" % seconds)
        # Far beyond the point limit: refused from the duration's lower bound, before any collision check.
        body = dict(self.request, options={"trajectory": {"max_velocity": 1e-5, "max_acceleration": 1e-5,
                                                          "dt": 0.001}})
        (status, _, ans), seconds = timed(h.request_json, self.port, "POST", "/v1/plan", body, timeout=60)
        self.assertEqual((status, ans["error"]["code"]), (400, "too_many_points"), ans)
        self.assertIn("at least", ans["error"]["message"])
        self.assertIn("options.trajectory.dt", ans["error"]["message"])

    # Range is ignored: the whole file once, 200.
    def test_range_headers_do_not_multiply_a_static_file(self):
        size = os.path.getsize(os.path.join(WEB, "index.html"))
        ranges = "bytes=" + ",".join(["0-"] * 1000)
        status, headers, body = h.request(self.port, "GET", "/index.html", extra_headers={"Range": ranges})
        self.assertEqual((status, len(body)), (200, size))
        status, _, body = h.request(self.port, "GET", "/index.html", extra_headers={"Range": "bytes=0-9"})
        self.assertEqual((status, len(body)), (200, size))

    # A header that says how to read the body must appear once.
    def test_repeated_entity_headers_are_refused(self):
        body = json.dumps(self.request).encode()
        for extra in (b"Content-Encoding: identity\r\nContent-Encoding: gzip\r\n",
                      b"Content-Type: text/plain\r\n",
                      b"Transfer-Encoding: identity\r\nTransfer-Encoding: chunked\r\n"):
            status, _, ans = h.raw(self.port, d.post("/v1/plan", body, extra=extra, connection=b"close"))
            self.assertEqual(status, 400, extra)
            self.assertEqual(json.loads(ans)["error"]["code"], "invalid_header", extra)

    # Smaller items: /v1/ik refuses refine; a key holding U+0000 is named whole.
    def test_ik_refuses_refine_and_nul_keys_are_named_whole(self):
        status, _, ans = h.request_json(self.port, "POST", "/v1/ik", dict(self.request, options={"refine": "free"}))
        self.assertEqual((status, ans["error"]["code"]), (400, "invalid_field"), ans)
        self.assertIn("options.refine", ans["error"]["message"])
        body = b'{"start": {"id": 1}, "goal": {"id": 2}, "a\\u0000tail": 1}'
        status, _, ans = h.request_json(self.port, "POST", "/v1/plan", body)
        self.assertEqual((status, ans["error"]["code"]), (400, "unknown_field"), ans)
        self.assertIn("a\\u0000tail", ans["error"]["message"])

    # The trajectories of a batch share one point budget (--max-batch-points).
    def test_batch_trajectories_share_one_point_budget(self):
        body = dict(self.request, options={"trajectory": TRAJECTORY})
        status, _, one = h.request_json(self.port, "POST", "/v1/plan", body)
        self.assertEqual(status, 200, one)
        points = len(one["trajectory"]["points"])
        server = h.Server(self.store, "--max-batch-points", str(int(2.5 * points)))
        try:
            status, _, ans = h.request_json(server.port, "POST", "/v1/plan/batch", {"queries": [body] * 6})
            self.assertEqual(status, 200, ans)
            ok = [r for r in ans["results"] if "trajectory" in r]
            refused = [r["error"] for r in ans["results"] if "error" in r]
            self.assertEqual((len(ok), len(refused)), (2, 4), ans["results"])
            for e in refused:
                self.assertEqual(e["code"], "too_many_points")
                self.assertIn("--max-batch-points", e["message"])
            self.assertLessEqual(sum(len(r["trajectory"]["points"]) for r in ok), 2.5 * points)
        finally:
            server.stop()


class SlowStoreTest(unittest.TestCase):
    """Servers and deployments of their own on a slower store: disconnects, batch time, truncation."""

    @classmethod
    def setUpClass(cls):
        cls.slow_store = h.fresh_dir("limits-slow")
        h.build_roadmap(cls.slow_store, samples=16, cube=0.04)

    def gone_clients_cost_nothing(self, port, count=10):
        for k in range(count):
            send_and_close(port, SLOW[k % 2])
        time.sleep(0.1)
        (status, _, ans), seconds = timed(h.request_json, port, "POST", "/v1/plan", SLOW[0], timeout=60)
        self.assertEqual(status, 200, ans)
        # Computed one after another they would take count x 0.5 s; gone, each stops within 20 ms or so.
        self.assertLess(seconds, 2.0, "a plan waited %.1f s behind %d clients that had gone" % (seconds, count))

    # Queued and computing work of clients that closed their connection is dropped.
    def test_work_for_clients_that_are_gone_is_cancelled(self):
        server = h.Server(self.slow_store, "--threads", "1", "--max-in-flight", "1")
        try:
            self.gone_clients_cost_nothing(server.port)
            metrics = h.request(server.port, "GET", "/metrics")[2].decode()
            self.assertIn('roadmap_requests_total{route="/v1/plan",status="504"}', metrics)
        finally:
            server.stop()
        dep = d.Deployment(self.slow_store, env={"THREADS": "1", "MAX_IN_FLIGHT": "1"})
        try:
            self.gone_clients_cost_nothing(dep.port)
        finally:
            self.assertEqual(dep.stop(), 0)

    # A batch ends within --max-batch-ms (queue waits included); the rest answer deadline_exceeded.
    def test_a_batch_ends_within_its_total_time(self):
        server = h.Server(self.slow_store, "--threads", "1", "--max-in-flight", "1", "--max-batch-ms", "800")
        try:
            (status, _, ans), seconds = timed(h.request_json, server.port, "POST", "/v1/plan/batch",
                                              {"queries": SLOW * 30}, timeout=60)  # well past the budget
            self.assertEqual(status, 200, ans)
            self.assertLess(seconds, 2.5, "a batch with 800 ms took %.1f s" % seconds)
            late = [r["error"] for r in ans["results"] if "error" in r]
            self.assertTrue(late, ans)
            for e in late:
                self.assertEqual(e["code"], "deadline_exceeded", e)
                self.assertIn("--max-batch-ms", e["message"])
        finally:
            server.stop()

    # serve.sh passes a default deadline within MAX_TIMEOUT_MS, a batch time, and an nginx
    # read timeout above both; an inconsistent setting stops it before anything starts.
    def test_serve_sh_is_consistent_with_every_limit_it_passes(self):
        run_dir = h.fresh_dir("limits-run")
        dep = d.Deployment(self.slow_store, env={"MAX_TIMEOUT_MS": "5000", "MAX_BATCH_MS": "900",
                                                  "THREADS": "1", "MAX_IN_FLIGHT": "1", "RUN_DIR": run_dir})
        try:
            with open(os.path.join(run_dir, "nginx.conf")) as f:
                conf = f.read()
            self.assertIn("proxy_read_timeout 75s;", conf)  # 60 s of queue + 5 s of deadline + 10 s
            self.assertIn("max_ranges 1;", conf)
            status, _, ans = h.request_json(dep.port, "POST", "/v1/plan", dict(SLOW[0], options={"timeout_ms": 6000}))
            self.assertEqual((status, ans["error"]["code"]), (400, "invalid_field"), ans)
            (status, _, ans), seconds = timed(h.request_json, dep.port, "POST", "/v1/plan/batch",
                                              {"queries": SLOW * 30}, timeout=60)  # well past the budget
            self.assertEqual(status, 200, ans)
            self.assertLess(seconds, 2.5)
            self.assertTrue(any("--max-batch-ms" in r.get("error", {}).get("message", "") for r in ans["results"]))
        finally:
            self.assertEqual(dep.stop(), 0)
        env = dict(os.environ, BUILD=h.BIN, DATA=self.slow_store, PORT=str(d.free_port()))
        for bad in ({"MAX_TIMEOUT_MS": "5000", "TIMEOUT_MS": "7000"}, {"MAX_QUEUE": "-1"}, {"MAX_BATCH_MS": "1e3"}):
            out = subprocess.run([d.SERVE], env=dict(env, **bad), capture_output=True, text=True, timeout=30)
            self.assertEqual(out.returncode, 2, (bad, out.stderr))
            self.assertIn(list(bad)[-1], out.stderr)

    # Through nginx too: the whole file once.
    def test_range_through_nginx(self):
        dep = d.Deployment(self.slow_store)
        try:
            size = os.path.getsize(os.path.join(WEB, "index.html"))
            ranges = "bytes=" + ",".join(["0-"] * 2000)
            status, _, body = h.request(dep.port, "GET", "/index.html", extra_headers={"Range": ranges})
            self.assertIn(status, (200, 206))
            self.assertLessEqual(len(body), size)
            # Through nginx: it passes repeated lines on; the server refuses them.
            extra = b"Content-Encoding: identity\r\nContent-Encoding: gzip\r\n"
            status, _, ans = h.raw(dep.port, d.post("/v1/plan", json.dumps(SLOW[0]), extra=extra, connection=b"close"))
            self.assertEqual((status, json.loads(ans)["error"]["code"]), (400, "invalid_header"))
        finally:
            self.assertEqual(dep.stop(), 0)

    # A shard truncated under a running server is store_damaged, and the server keeps running.
    def test_a_shard_truncated_while_mapped_is_store_damaged(self):
        store = h.fresh_dir("limits-truncated")
        h.build_roadmap(store, samples=8)
        for which in ("bare", "deployment"):
            subprocess.run(["rm", "-rf", store], check=True)
            h.build_roadmap(store, samples=8)
            proc = h.Server(store) if which == "bare" else d.Deployment(store)
            port = proc.port
            try:
                status, _, ans = h.request_json(port, "POST", "/v1/plan", {"start": {"id": 5}, "goal": {"id": 3000}})
                self.assertEqual(status, 200, ans)
                for path in h.shard_files(store):
                    os.truncate(path, 0)
                codes = set()
                for k in range(6):
                    req = {"start": {"id": 61 * k + 1}, "goal": {"id": 4000 - 71 * k}}
                    status, _, ans = h.request_json(port, "POST", "/v1/plan", req)
                    codes.add((status, ans.get("error", {}).get("code")))
                self.assertEqual(codes, {(500, "store_damaged")}, which)
                self.assertEqual(h.request(port, "GET", "/v1/health")[0], 200)
            finally:
                self.assertEqual(proc.stop(), 0, which)


class CatalogLockTest(unittest.TestCase):
    """A locked catalog is waited for, never moved aside; builds in one store take turns."""

    def test_a_locked_catalog_is_waited_for_not_moved_aside(self):
        store = h.fresh_dir("limits-locked")
        h.build_roadmap(store, samples=6)
        catalog = os.path.join(store, "catalog.sqlite")
        holder = sqlite3.connect(catalog, timeout=0, isolation_level=None, check_same_thread=False)
        holder.execute("BEGIN EXCLUSIVE")
        holder.execute("CREATE TABLE held_commit (x)")  # the lock holder's work must stay in the live catalog
        release = threading.Timer(1.5, lambda: holder.execute("COMMIT"))
        release.start()
        try:
            out = subprocess.run([h.BUILD, "--out", store, "--samples", "7", "--json"], capture_output=True,
                                 text=True, timeout=120)
        finally:
            release.join()
            holder.close()
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertEqual(glob.glob(catalog + ".corrupt-*"), [], out.stderr)
        self.assertNotIn("moved aside", out.stderr)
        listing = json.loads(subprocess.run([h.BUILD, "--out", store, "--list", "--json"], capture_output=True,
                                            text=True, check=True).stdout)["roadmaps"]
        self.assertEqual(len([r for r in listing if r["status"] == "complete"]), 2, listing)
        with sqlite3.connect(catalog) as con:
            self.assertEqual(con.execute("SELECT count(*) FROM sqlite_master WHERE name = 'held_commit'").fetchone(), (1,))

    def test_two_builds_in_one_store_take_turns(self):
        store = h.fresh_dir("limits-two")
        h.build_roadmap(store, samples=6)
        procs = [subprocess.Popen([h.BUILD, "--out", store, "--samples", str(s), "--keep", "5", "--json"],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for s in (9, 10)]
        outs = [p.communicate(timeout=120) for p in procs]
        for p, (_, err) in zip(procs, outs):
            self.assertEqual(p.returncode, 0, err)
        listing = json.loads(subprocess.run([h.BUILD, "--out", store, "--list", "--json"], capture_output=True,
                                            text=True, check=True).stdout)["roadmaps"]
        self.assertEqual(len([r for r in listing if r["status"] == "complete"]), 3, listing)
        self.assertEqual(glob.glob(os.path.join(store, "catalog.sqlite.corrupt-*")), [])


if __name__ == "__main__":
    unittest.main()
