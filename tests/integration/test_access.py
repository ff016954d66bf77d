"""Access control over HTTP (docs/http.md "Access control"): bearer tokens, scopes, scenes of their own client,
per-client shares of the scene budget, the token file reread on SIGHUP, tokens kept out of the log."""
import os
import random
import signal
import subprocess
import sys
import time
import unittest

import deployment as dep
import harness as h
import reference_model as ref

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))),
                                "clients", "python", "src"))
import roadmap_client as rc  # noqa: E402

TOKEN_A = "tokA-7f3c9e1d2b4a6081c5e7f9a0"
TOKEN_B = "tokB-2d4f6a8c0e1b3d5f7a9c1e3b"
TOKEN_VIEWER = "tokV-9a8b7c6d5e4f3a2b1c0d9e8f"
TOKEN_NEW = "tokN-5c4b3a2f1e0d9c8b7a6f5e4d"
WRONG = "tokW-0000111122223333444455556"
EVERY_TOKEN = (TOKEN_A, TOKEN_B, TOKEN_VIEWER, TOKEN_NEW, WRONG)
TOKENS = ("# the test fleet\n%s arm-a read,write\n%s arm-b read,write\n\n%s viewer read  # a dashboard\n"
          % (TOKEN_A, TOKEN_B, TOKEN_VIEWER))
REALM = 'Bearer realm="roadmap"'


def bearer(token):
    return {"Authorization": "Bearer " + token}


def write_file(path, text):
    with open(path, "w") as f:
        f.write(text)


def poll(check, seconds=20):
    deadline = time.time() + seconds
    while time.time() < deadline:
        if check():
            return True
        time.sleep(0.05)
    return False


class AccessTest(h.ServerTestCase):
    SCRATCH = "access"

    @classmethod
    def server_args(cls):
        cls.tokens = os.path.join(cls.store, "tokens.txt")
        write_file(cls.tokens, TOKENS)
        # Two clients may write: each has half of the 1 MB budget and 6 of the 12 scenes.
        return ("--auth-tokens", cls.tokens, "--scene-budget-mb", "1", "--max-scenes", "12")

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        _, _, cls.info = cls.call("GET", "/v1/roadmap", token=TOKEN_A)

    @classmethod
    def call(cls, method, path, body=None, token=None, port=None):
        return h.request_json(port or cls.port, method, path, body, extra_headers=bearer(token) if token else None)

    def put(self, token, name, obstacles):
        return self.call("PUT", "/v1/scenes/" + name, {"obstacles": obstacles}, token)

    def test_a_request_without_a_token_is_refused_with_401_and_www_authenticate(self):
        for method, path, body in (("GET", "/v1/roadmap", None), ("GET", "/v1/scenes", None),
                                   ("POST", "/v1/plan", {"start": {"id": 0}, "goal": {"id": 1}}),
                                   ("PUT", "/v1/scenes/cell", {"obstacles": []}), ("DELETE", "/v1/scenes/cell", None),
                                   ("GET", "/v1/robots", None)):
            status, headers, answer = self.call(method, path, body)
            self.assertEqual(status, 401, (method, path, answer))
            self.assertEqual(headers.get("www-authenticate"), REALM)
            self.assertEqual(answer["error"]["code"], "unauthorized")
        for header in ("Basic " + TOKEN_A, "Bearer", "Bearer " + TOKEN_A + " more", TOKEN_A):
            status, headers, answer = h.request_json(self.port, "GET", "/v1/roadmap", extra_headers={"Authorization": header})
            self.assertEqual((status, answer["error"]["code"]), (401, "unauthorized"), header)
            self.assertEqual(headers.get("www-authenticate"), REALM)
            self.assertNotIn(TOKEN_A, answer["error"]["message"])

    def test_an_unauthorized_body_is_never_read(self):
        # Headers only, announcing a megabyte: the refusal comes at once, not after a read timeout.
        head = ("POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 1000000\r\n"
                "Authorization: Bearer %s\r\n\r\n" % WRONG).encode()
        t0 = time.monotonic()
        status, _, body = h.raw(self.port, head, timeout=3)
        self.assertEqual(status, 403, body)
        self.assertLess(time.monotonic() - t0, 3)

    def test_a_token_the_file_lacks_is_forbidden(self):
        for method, path in (("GET", "/v1/roadmap"), ("GET", "/v1/scenes"), ("DELETE", "/v1/scenes/cell")):
            status, headers, answer = self.call(method, path, token=WRONG)
            self.assertEqual((status, answer["error"]["code"]), (403, "forbidden"), (method, path))
            self.assertNotIn(WRONG, answer["error"]["message"])
        status, _, _ = self.call("GET", "/v1/roadmap", token=TOKEN_A[:-1])  # a prefix of a real token
        self.assertEqual(status, 403)

    def test_a_read_only_token_queries_but_cannot_put_or_delete(self):
        self.assertEqual(self.call("GET", "/v1/roadmap", token=TOKEN_VIEWER)[0], 200)
        self.assertEqual(self.call("GET", "/v1/scenes", token=TOKEN_VIEWER)[0], 200)
        self.assertEqual(self.call("POST", "/v1/fk", {"config": {"id": 0}}, token=TOKEN_VIEWER)[0], 200)
        status, _, answer = self.call("POST", "/v1/plan", {"start": {"id": 0}, "goal": {"id": 1}}, token=TOKEN_VIEWER)
        self.assertEqual(status, 200, answer)
        status, _, answer = self.put(TOKEN_VIEWER, "view", [])
        self.assertEqual((status, answer["error"]["code"]), (403, "forbidden"))
        self.assertIn("write", answer["error"]["message"])
        self.assertEqual(self.call("DELETE", "/v1/scenes/view", token=TOKEN_VIEWER)[0], 403)

    def test_another_client_cannot_see_replace_or_delete_a_scene(self):
        sphere = {"type": "sphere", "center": [0.0, 0.1, 0.2], "radius": 0.04}
        status, _, mine = self.put(TOKEN_A, "private", [sphere])
        self.assertEqual(status, 201, mine)
        status, _, answer = self.call("GET", "/v1/scenes/private", token=TOKEN_B)
        self.assertEqual((status, answer["error"]["code"]), (404, "scene_not_found"))
        _, _, listed = self.call("GET", "/v1/scenes", token=TOKEN_B)
        self.assertNotIn("private", [s["name"] for s in listed["scenes"]])
        self.assertEqual(self.call("DELETE", "/v1/scenes/private", token=TOKEN_B)[0], 404)
        status, _, theirs = self.put(TOKEN_B, "private", [])
        self.assertEqual(status, 201)  # a scene of B's own, not a replacement of A's
        self.assertFalse(theirs["replaced"])
        _, _, still = self.call("GET", "/v1/scenes/private", token=TOKEN_A)
        self.assertEqual((still["version"], still["digest"]), (mine["version"], mine["digest"]))
        _, _, listed = self.call("GET", "/v1/scenes", token=TOKEN_A)
        self.assertIn("private", [s["name"] for s in listed["scenes"]])

    def test_a_plan_naming_its_scene_avoids_its_sphere_after_another_client_uploads_that_name(self):
        robot = self.info["robot"]
        rng = random.Random(11)
        found = None
        for _ in range(40):  # a query whose free answer passes through a sphere placed on its path
            body = {"start": {"id": rng.randrange(self.n)}, "goal": {"id": rng.randrange(self.n)}}
            status, _, bare = self.call("POST", "/v1/plan", body, token=TOKEN_A)
            if status != 200 or bare["status"] != "ok":
                continue
            lengths = [w["lengths"] for w in bare["waypoints"]]
            a, b = lengths[(len(lengths) - 1) // 2], lengths[(len(lengths) - 1) // 2 + 1]
            middle = [[(x + y) / 2 for x, y in zip(sa, sb)] for sa, sb in zip(a, b)]  # halfway along a motion
            sphere = {"type": "sphere", "center": list(ref.tip(middle, robot)), "radius": 0.02}
            if ref.min_sphere_clearance(lengths, robot, sphere["center"], sphere["radius"]) < 0:
                found = body, sphere
                break
        self.assertIsNotNone(found, "no query passes through a sphere on its own path")
        body, sphere = found
        named = dict(body, scene="cell")
        _, _, scene_a = self.put(TOKEN_A, "cell", [sphere])

        def assert_clear(answer):
            self.assertEqual(answer["scene"]["digest"], scene_a["digest"])
            if answer["status"] == "ok":
                lengths = [w["lengths"] for w in answer["waypoints"]]
                self.assertGreater(ref.min_sphere_clearance(lengths, robot, sphere["center"], sphere["radius"]), 0)

        status, _, before = self.call("POST", "/v1/plan", named, token=TOKEN_A)
        self.assertEqual(status, 200, before)
        assert_clear(before)
        status, _, scene_b = self.put(TOKEN_B, "cell", [])
        self.assertIn(status, (200, 201))
        for path, wrap in (("/v1/plan", lambda q: q), ("/v1/plan/batch", lambda q: {"queries": [q]})):
            status, _, after = self.call("POST", path, wrap(named), token=TOKEN_A)
            self.assertEqual(status, 200, after)
            assert_clear(after["results"][0] if "results" in after else after)
        _, _, b_answer = self.call("POST", "/v1/plan", named, token=TOKEN_B)
        self.assertEqual(b_answer["scene"]["digest"], scene_b["digest"])

    def test_one_clients_uploads_never_drop_another_clients_scenes(self):
        _, _, kept = self.put(TOKEN_A, "kept", [{"type": "sphere", "center": [0.1, 0.1, 0.1], "radius": 0.02}])
        # About 3,000 prepared cloud points a scene, 6 of them: more than the whole 1 MB budget.
        for k in range(6):
            cloud = {"type": "points", "points": h.sphere_cloud([0.1, -0.1, 0.2 + 0.001 * k], 0.05, 3000, 6),
                     "radius": 0.005}
            status, _, answer = self.put(TOKEN_B, "bulk-%d" % k, [cloud])
            self.assertIn(status, (200, 201), answer)
        _, _, listed_b = self.call("GET", "/v1/scenes", token=TOKEN_B)
        self.assertLessEqual(listed_b["bytes"], listed_b["budget_bytes"])
        self.assertLessEqual(listed_b["budget_bytes"], (1 << 20) // 2)
        self.assertGreater(listed_b["dropped"], 0, "B's uploads fit in its share: the test shows nothing")
        for k in range(7):  # the count share: 6 scenes of B's at most
            self.put(TOKEN_B, "small-%d" % k, [])
        _, _, listed_b = self.call("GET", "/v1/scenes", token=TOKEN_B)
        self.assertLessEqual(len(listed_b["scenes"]), 6)
        status, _, still = self.call("GET", "/v1/scenes/kept", token=TOKEN_A)
        self.assertEqual((status, still.get("version")), (200, kept["version"]))

    def test_health_metrics_and_the_viewer_stay_open(self):
        self.assertEqual(h.request(self.port, "GET", "/v1/health")[0], 200)
        self.assertEqual(h.request(self.port, "GET", "/metrics")[0], 200)
        self.assertEqual(h.request(self.port, "GET", "/")[0], 200)

    def test_the_python_client_sends_its_token(self):
        url = "http://127.0.0.1:%d" % self.port
        a = rc.RoadmapClient(url, token=TOKEN_A)
        a.put_scene("client-cell", [rc.Sphere([0.0, 0.1, 0.25], 0.03)])
        answer = a.plan(rc.PlanRequest(rc.ConfigId(0), rc.ConfigId(1), scene="client-cell"))
        self.assertEqual(answer.raw["scene"]["name"], "client-cell")
        self.assertIn("client-cell", [s.name for s in a.scenes()])
        self.assertNotIn("client-cell", [s.name for s in rc.RoadmapClient(url, token=TOKEN_B).scenes()])
        with self.assertRaises(rc.ApiError) as none:
            rc.RoadmapClient(url).roadmap()
        self.assertEqual((none.exception.code, none.exception.http_status), ("unauthorized", 401))
        with self.assertRaises(rc.ApiError) as read_only:
            rc.RoadmapClient(url, token=TOKEN_VIEWER).put_scene("x", [])
        self.assertEqual((read_only.exception.code, read_only.exception.http_status), ("forbidden", 403))
        self.assertNotIn(TOKEN_VIEWER, str(read_only.exception))
        with self.assertRaises(rc.InvalidRequest):
            rc.RoadmapClient(url, token="has space")

    def test_the_start_says_access_control_is_on_and_tokens_never_reach_the_log(self):
        for token in EVERY_TOKEN:  # refused and accepted ones, in the header and mangled
            self.call("GET", "/v1/scenes", token=token)
            h.request(self.port, "GET", "/v1/roadmap", extra_headers={"Authorization": "Basic " + token})
        self.call("GET", "/v1/scenes/" + "x" * 80, token=TOKEN_A)
        log = self.server.log_text()
        self.assertIn("access control: on, 3 tokens of 3 clients (2 may write)", log)
        for token in EVERY_TOKEN:
            self.assertNotIn(token, log)
        self.assertRegex(log, r"GET /v1/scenes 200 [0-9.]+ms client=arm-a")


class AccessServerTest(unittest.TestCase):
    """Servers of their own: flags at start, a reread token file."""

    @classmethod
    def setUpClass(cls):
        cls.store = h.fresh_dir("access-own")
        h.build_roadmap(cls.store)

    def test_without_a_token_file_access_control_is_off_and_says_so(self):
        server = h.Server(self.store)
        try:
            self.assertEqual(h.request(server.port, "GET", "/v1/roadmap")[0], 200)
            self.assertIn("access control: off (no --auth-tokens): every client may read and write every scene",
                          server.log_text())
        finally:
            server.stop()

    def test_a_malformed_token_file_refuses_to_start_naming_the_line(self):
        path = os.path.join(self.store, "bad-tokens.txt")
        write_file(path, "# ok so far\n%s arm-a read\n%s arm-b admin\n" % (TOKEN_A, TOKEN_B))
        out = subprocess.run([h.SERVER, "--data", self.store, "--port", "0", "--auth-tokens", path],
                             capture_output=True, text=True, timeout=30)
        self.assertNotEqual(out.returncode, 0)
        self.assertIn(path + " line 3: the scopes are not", out.stderr)
        self.assertNotIn(TOKEN_B, out.stderr + out.stdout)
        out = subprocess.run([h.SERVER, "--data", self.store, "--port", "0", "--auth-tokens", path + ".missing"],
                             capture_output=True, text=True, timeout=30)
        self.assertNotEqual(out.returncode, 0)
        self.assertIn("cannot read the token file", out.stderr)

    def test_auth_health_asks_health_and_metrics_for_the_read_scope(self):
        path = os.path.join(self.store, "health-tokens.txt")
        write_file(path, TOKENS)
        server = h.Server(self.store, "--auth-tokens", path, "--auth-health", ready_headers=bearer(TOKEN_VIEWER))
        try:
            for route in ("/v1/health", "/metrics"):
                status, headers, _ = h.request(server.port, "GET", route)
                self.assertEqual((status, headers.get("www-authenticate")), (401, REALM), route)
                self.assertEqual(h.request(server.port, "GET", route, extra_headers=bearer(TOKEN_VIEWER))[0], 200)
            self.assertEqual(h.request(server.port, "GET", "/")[0], 200)  # the viewer's files: always open
        finally:
            server.stop()

    def test_sighup_rereads_the_token_file_adding_and_revoking_tokens(self):
        path = os.path.join(self.store, "reload-tokens.txt")
        write_file(path, TOKENS)
        server = h.Server(self.store, "--auth-tokens", path)
        port = server.port
        try:
            kept = h.request_json(port, "PUT", "/v1/scenes/kept", {"obstacles": []}, extra_headers=bearer(TOKEN_A))[2]
            status_of = lambda token: h.request(port, "GET", "/v1/scenes", extra_headers=bearer(token))[0]  # noqa: E731
            self.assertEqual((status_of(TOKEN_NEW), status_of(TOKEN_B)), (403, 200))
            write_file(path, "%s arm-a read,write\n%s arm-c read\n" % (TOKEN_A, TOKEN_NEW))
            server.signal(signal.SIGHUP)
            self.assertTrue(poll(lambda: status_of(TOKEN_NEW) == 200), server.log_text())
            self.assertEqual(status_of(TOKEN_B), 403)
            _, _, still = h.request_json(port, "GET", "/v1/scenes/kept", extra_headers=bearer(TOKEN_A))
            self.assertEqual(still["version"], kept["version"])
            # A bad file keeps the tokens in force and says why.
            write_file(path, "%s arm-a read,write\nnot a line of three fields at all\n" % TOKEN_A)
            server.signal(signal.SIGHUP)
            self.assertTrue(poll(lambda: "the token file was not reloaded" in server.log_text()), server.log_text())
            self.assertIn("line 2: expected TOKEN CLIENT SCOPES, found 8 fields", server.log_text())
            self.assertEqual((status_of(TOKEN_NEW), status_of(TOKEN_A)), (200, 200))
            for token in EVERY_TOKEN:
                self.assertNotIn(token, server.log_text())
        finally:
            server.stop()


class AccessDeploymentTest(unittest.TestCase):
    """scripts/serve.sh passes AUTH_TOKENS and AUTH_HEALTH on; nginx passes the header and the refusals through."""

    def test_serve_sh_passes_the_token_file_and_rereads_it_on_sighup(self):
        store = h.fresh_dir("access-deploy")
        h.build_roadmap(store)
        path = os.path.join(store, "tokens.txt")
        write_file(path, TOKENS)
        d = dep.Deployment(store, env={"AUTH_TOKENS": path})
        try:
            status, headers, answer = h.request_json(d.port, "GET", "/v1/roadmap")
            self.assertEqual((status, headers.get("www-authenticate"), answer["error"]["code"]),
                             (401, REALM, "unauthorized"))
            self.assertEqual(h.request(d.port, "GET", "/v1/roadmap", extra_headers=bearer(TOKEN_A))[0], 200)
            status, _, answer = h.request_json(d.port, "PUT", "/v1/scenes/x", {"obstacles": []},
                                               extra_headers=bearer(TOKEN_VIEWER))
            self.assertEqual((status, answer["error"]["code"]), (403, "forbidden"))
            write_file(path, TOKENS + "%s arm-c read\n" % TOKEN_NEW)
            d.signal(signal.SIGHUP)
            self.assertTrue(poll(lambda: h.request(d.port, "GET", "/v1/roadmap", extra_headers=bearer(TOKEN_NEW))[0]
                                 == 200), d.log_text())
            for token in EVERY_TOKEN:
                self.assertNotIn(token, d.log_text())
        finally:
            self.assertEqual(d.stop(), 0, d.log_text())

    def test_the_healthcheck_sends_a_read_token_when_health_needs_one(self):
        store = h.fresh_dir("access-health")
        h.build_roadmap(store)
        path = os.path.join(store, "tokens.txt")
        write_file(path, "%s arm-c write\n%s" % (TOKEN_NEW, TOKENS))  # the first token cannot read
        d = dep.Deployment(store, env={"AUTH_TOKENS": path, "AUTH_HEALTH": "1"}, wait=False)
        check = os.path.join(dep.ROOT, "docker", "healthcheck.sh")
        try:
            env = dict(os.environ, PORT=str(d.port), AUTH_TOKENS=path, AUTH_HEALTH="1")
            self.assertTrue(poll(lambda: subprocess.run([check], env=env).returncode == 0, 30), d.log_text())
            self.assertNotEqual(subprocess.run([check], env=dict(env, AUTH_HEALTH="0")).returncode, 0)
        finally:
            self.assertEqual(d.stop(), 0, d.log_text())


if __name__ == "__main__":
    unittest.main()
