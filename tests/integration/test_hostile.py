"""The default deployment (scripts/serve.sh) under hostile and unlucky clients, on loopback.

Each limit of docs/deployment.md ("Why each limit") is a test here, and so is each attack the deployment
withstands. Every test is bounded in time; the slow-sender test runs about ten seconds.
"""
import json
import os
import signal
import socket
import struct
import subprocess
import threading
import time
import unittest

import deployment as d
import harness as h

# Exact queries ("none") on coarse cubes take about half a second on one thread (as in test_server.py).
SLOW = [{"start": {"point": [0.3, 0.0, 0.0]}, "goal": {"point": [-0.3, 0.0, 0.0]}, "options": {"refine": "none"}},
        {"start": {"point": [0.0, 0.3, 0.1]}, "goal": {"point": [0.0, -0.3, 0.1]}, "options": {"refine": "none"}}]
PLAN = {"start": {"id": 1000}, "goal": {"id": 150000}}


def timed(fn, *args, **kw):
    start = time.monotonic()
    out = fn(*args, **kw)
    return out, time.monotonic() - start


def overwrite_offsets(path, value=0x7FFFFFFF):
    """The offsets table after its first entry replaced by `value`, in place."""
    with open(path, "r+b") as f:
        head = f.read(128)
        cube_begin, cube_end = struct.unpack_from("<QQ", head, 56)
        f.seek(128 + 4)
        f.write(struct.pack("<I", value) * (cube_end - cube_begin))


class HostileClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.store = h.fresh_dir("hostile")
        cls.summary = h.build_roadmap(cls.store)
        cls.n = cls.summary["configurations"]
        cls.dep = d.Deployment(cls.store)
        cls.port = cls.dep.port

    @classmethod
    def tearDownClass(cls):
        cls.dep.stop()

    def setUp(self):
        self.assertTrue(self.dep.alive(), "the deployment died in an earlier test")

    def health_fast(self, limit=2.0):
        (status, _, _), seconds = timed(h.request, self.port, "GET", "/v1/health", timeout=limit + 5)
        self.assertEqual(status, 200)
        self.assertLess(seconds, limit)

    def assertRefusedClean(self, data, status, code=None):
        """The single answer to `data` is `status`, its body valid UTF-8 JSON holding no byte >= 0x80."""
        out, _, _ = d.exchange(self.port, data, timeout=5)
        got = d.responses(out)
        self.assertTrue(got, out)
        self.assertEqual(got[0][0], status, got[0])
        body = got[0][2]
        body.decode("utf-8")
        self.assertFalse(any(b >= 0x80 for b in body), body)
        if code:
            self.assertEqual(json.loads(body)["error"]["code"], code, body)
        return json.loads(body) if body.startswith(b"{") else body

    # Slow senders: 64 connections trickle headers or bodies for ten seconds; health and plans answer fast.
    def test_slow_senders_do_not_starve_health_or_plans(self):
        socks = []
        for i in range(64):
            s = socket.create_connection(("127.0.0.1", self.port), timeout=5)
            if i % 2:
                s.sendall(b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 500\r\n\r\n")
            else:
                s.sendall(b"GET /v1/health HTTP/1.1\r\nHost: x\r\n")
            socks.append(s)
        stop = threading.Event()

        def trickle():
            while not stop.is_set():
                for s in socks:
                    try:
                        s.send(b"a" if socks.index(s) % 2 else b"X")
                    except OSError:
                        pass
                stop.wait(0.5)

        t = threading.Thread(target=trickle)
        t.start()
        try:
            worst, end = 0.0, time.monotonic() + 10
            while time.monotonic() < end:
                (status, _, _), s1 = timed(h.request, self.port, "GET", "/v1/health", timeout=15)
                self.assertEqual(status, 200)
                (status, _, ans), s2 = timed(h.request_json, self.port, "POST", "/v1/plan", PLAN, timeout=15)
                self.assertEqual(status, 200, ans)
                worst = max(worst, s1, s2)
                time.sleep(1.0)
            self.assertLess(worst, 2.0, "a health check or plan waited behind slow senders")
        finally:
            stop.set()
            t.join()
            for s in socks:
                s.close()

    # A header block of tens of megabytes is refused early; resident memory stays flat.
    def test_huge_header_block_is_refused_and_memory_stays_flat(self):
        before = self.dep.rss_kb()
        line = b"X-Pad: " + b"a" * 50 + b"\r\n"
        block = line * (65536 // len(line))
        status, sent = None, 0
        with socket.create_connection(("127.0.0.1", self.port), timeout=10) as s:
            s.sendall(b"GET /v1/health HTTP/1.1\r\nHost: x\r\n")
            try:
                while sent < 40 << 20:
                    s.sendall(block)
                    sent += len(block)
                s.sendall(b"\r\n")
            except OSError:
                pass
            try:
                s.settimeout(10)
                out = s.recv(65536)
                status = int(out.split()[1]) if out else None
            except OSError:
                pass
        after = self.dep.rss_kb()
        self.assertNotEqual(status, 200, "a 40 MB header block was accepted")
        self.assertIn(status, (None, 400, 431, 494))
        self.assertLess(after - before, 30 * 1024, "resident memory rose by %d KB" % (after - before))
        self.health_fast()

    # Smuggling: a GET's body, two Content-Lengths, Content-Length beside Transfer-Encoding.
    def test_bodies_on_get_and_ambiguous_lengths_are_refused_nothing_smuggled(self):
        hidden = d.post("/v1/fk", '{"config": {"id": 5}}', extra=b"X-Request-Id: smuggled-get\r\n")
        out, _, _ = d.exchange(self.port, d.get("/v1/health", b"Content-Length: %d\r\n" % len(hidden)) + hidden)
        got = d.responses(out)
        self.assertEqual(got[0][0], 400, got)
        self.assertEqual(len(got), 1, "the body of a GET was answered as a request: %r" % got)
        hidden = d.post("/v1/fk", '{"config": {"id": 6}}', extra=b"X-Request-Id: smuggled-cl\r\n")
        body = b'{"config": {"id": 7}}'
        two = (b"POST /v1/fk HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: %d\r\n"
               b"Content-Length: %d\r\n\r\n%s%s" % (len(body), len(body) + len(hidden), body, hidden))
        got = d.responses(d.exchange(self.port, two)[0])
        self.assertEqual([g[0] for g in got], [400], got)
        te = (b"POST /v1/fk HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: %d\r\n"
              b"Transfer-Encoding: chunked\r\n\r\n0\r\n\r\n%s" % (len(hidden) + 5, hidden))
        got = d.responses(d.exchange(self.port, te)[0])
        self.assertEqual([g[0] for g in got], [400], got)
        self.assertNotIn("smuggled", d.log_through_marker(self.dep, self.port))

    # Pipelined requests in one segment are all answered, in order.
    def test_pipelined_requests_are_all_answered(self):
        batch = (d.get("/v1/health", b"X-Request-Id: pipe-1\r\n") +
                 d.post("/v1/plan", json.dumps(PLAN), b"X-Request-Id: pipe-2\r\n") +
                 d.post("/v1/fk", '{"config": {"id": 17}}', b"X-Request-Id: pipe-3\r\n") +
                 d.get("/v1/roadmap", b"X-Request-Id: pipe-4\r\n", connection=b"close"))
        got = d.responses(d.exchange(self.port, batch, timeout=10)[0])
        self.assertEqual([(g[0], g[1].get("x-request-id")) for g in got],
                         [(200, "pipe-%d" % k) for k in range(1, 5)])
        self.assertEqual(json.loads(got[1][2])["status"], "ok")
        self.assertEqual(json.loads(got[2][2])["id"], 17)

    # Invalid UTF-8 in a body, a path or a header: 400, and the raw bytes are never echoed.
    def test_invalid_utf8_is_a_400_without_raw_bytes(self):
        bad = b'{"start": {"id": 1}, "goal": {"id": 2}, "opt\xff\xfeions": {}}'
        self.assertRefusedClean(d.post("/v1/plan", bad, connection=b"close"), 400, "invalid_utf8")
        bad = b'{"start": {"id": 1}, "goal": {"point": [0, 0, "\xc0\xaf"]}}'
        self.assertRefusedClean(d.post("/v1/plan", bad, connection=b"close"), 400, "invalid_utf8")
        self.assertRefusedClean(d.get(b"/v1/heal\xffth", connection=b"close"), 400)
        self.assertRefusedClean(d.get(b"/v1/plan\xe2\x28\xa1", connection=b"close"), 400)
        self.assertRefusedClean(d.post("/v1/plan", json.dumps(PLAN), b"X-Note: caf\xe9\r\n", b"close"), 400)
        bad_type = (b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/js\xffon\r\nContent-Length: 2\r\n"
                    b"Connection: close\r\n\r\n{}")
        self.assertRefusedClean(bad_type, 400)
        self.health_fast()

    # Leniencies: HEAD, Content-Length -1, NUL, duplicate keys, non-integer ids, bad request lines.
    def test_head_is_get_without_a_body(self):
        out, _, _ = d.exchange(self.port, d.get("/v1/health", method=b"HEAD") + d.get("/v1/roadmap", connection=b"close"))
        got = d.responses(out, head_only={0})
        self.assertEqual([g[0] for g in got], [200, 200], out)
        self.assertEqual(got[0][2], b"")
        self.assertGreater(int(got[0][1]["content-length"]), 0)
        self.assertEqual(json.loads(got[1][2])["id"], self.summary["id"])

    def test_content_length_minus_one_is_a_400(self):
        data = (b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: -1\r\n"
                b"Connection: close\r\n\r\n{}")
        self.assertRefusedClean(data, 400)

    def test_nul_in_a_body_is_a_400(self):
        body = json.dumps(PLAN).encode() + b"\x00junk"
        ans = self.assertRefusedClean(d.post("/v1/plan", body, connection=b"close"), 400, "nul_in_body")
        self.assertIn("NUL", ans["error"]["message"])
        body = b'{"start": {"id": 1}, "goal": {"id": 2}, "options": {"metric": "an\x00gles"}}'
        self.assertRefusedClean(d.post("/v1/plan", body, connection=b"close"), 400, "nul_in_body")

    def test_duplicate_keys_are_a_400_naming_the_key(self):
        body = '{"start": {"id": 1}, "goal": {"id": 2}, "start": {"id": 3}}'
        ans = self.assertRefusedClean(d.post("/v1/plan", body, connection=b"close"), 400, "duplicate_key")
        self.assertIn('"start"', ans["error"]["message"])
        body = '{"start": {"id": 1}, "goal": {"id": 2}, "options": {"metric": "angles", "metric": "actuator"}}'
        ans = self.assertRefusedClean(d.post("/v1/plan", body, connection=b"close"), 400, "duplicate_key")
        self.assertIn("options", ans["error"]["message"])
        self.assertIn('"metric"', ans["error"]["message"])

    def test_ids_must_be_json_integers(self):
        for text in ("1.0", "1e2", "100.0", "1E1"):
            body = '{"start": {"id": %s}, "goal": {"id": 2}}' % text
            ans = self.assertRefusedClean(d.post("/v1/plan", body, connection=b"close"), 400, "invalid_field")
            self.assertIn("start.id", ans["error"]["message"])
        status, _, ans = h.request_json(self.port, "POST", "/v1/plan", {"start": {"id": 100}, "goal": {"id": 2}})
        self.assertEqual(status, 200, ans)

    def test_bad_request_lines_are_closed_promptly(self):
        for line in (b"GARBAGE\r\n\r\n", b"GET\r\n\r\n", b"GET /v1/health HTTP/9.9\r\n\r\n", b"\x16\x03\x01\x02\x00\x01\r\n\r\n"):
            out, seconds, closed = d.exchange(self.port, line, timeout=8)
            self.assertTrue(closed, line)
            self.assertLess(seconds, 1.5, "the connection was held %.1f s after %r" % (seconds, line))
            if out:
                self.assertGreaterEqual(int(out.split()[1]), 400)

    # A second deployment (or server) on a port in use refuses to start.
    def test_a_second_server_on_a_busy_port_refuses_to_start(self):
        second = d.Deployment(self.store, port=self.port, wait=False)
        try:
            code = second.proc.wait(20)
        except subprocess.TimeoutExpired:
            code = None
        finally:
            second.stop()
        self.assertNotIn(code, (None, 0), "a second deployment started on port %d" % self.port)
        upstream = self.dep.upstream_port()
        bare = subprocess.run([h.SERVER, "--data", self.store, "--port", str(upstream), "--no-verify"],
                              capture_output=True, text=True, timeout=20)
        self.assertNotEqual(bare.returncode, 0)
        self.assertIn("cannot bind", bare.stderr)
        for _ in range(20):
            status, _, ans = h.request_json(self.port, "GET", "/v1/health")
            self.assertEqual((status, ans["roadmap"]), (200, self.summary["id"]))

    # A burst of connections must not overflow the server's accept queue: nginx opens one per request,
    # and a dropped SYN is retried only after a second. cpp-httplib listens with a backlog of 5.
    def test_the_server_listens_with_a_deep_accept_queue(self):
        out = subprocess.run(["ss", "-ltnH", "sport = :%d" % self.dep.upstream_port()],
                             capture_output=True, text=True, check=True).stdout.split()
        self.assertEqual(out[0], "LISTEN", out)
        self.assertGreaterEqual(int(out[2]), 128, "listen backlog (ss Send-Q) of the server: %s" % out)

    # Probes that held: malformed bodies, chunked, gzip, lying lengths, 1000 headers, traversal, long URLs.
    def test_malformed_bodies_are_400s(self):
        bodies = [b"", b"{", b"}", b"[]", b"null", b"42", b'"x"', b"{'a': 1}", b'{"start": }', b'{"start" {"id": 1}}',
                  b'{"start": {"id": 1},}', b"\xef\xbb\xbf{}", b"[" * 5000, b'{"a": "\\ud800"}', b'{"a": "\\x41"}',
                  b"{" + b'"k": 1, ' * 1000, b'{"start": {"id": 01}, "goal": {"id": 2}}', b"tru", b"NaN",
                  b'{"start": {"id": -0}, "goal": {"id": 1e999}}']
        for body in bodies:
            out, _, _ = d.exchange(self.port, d.post("/v1/plan", body, connection=b"close"))
            got = d.responses(out)
            self.assertTrue(got, body)
            self.assertIn(got[0][0], (400, 422), body)
            self.assertIn("code", json.loads(got[0][2])["error"])
        self.health_fast()

    def test_chunked_bodies_are_read_whole_and_gzip_is_refused(self):
        body = json.dumps(PLAN).encode()
        chunked = (b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                   b"Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n%x\r\n%s\r\n%x\r\n%s\r\n0\r\n\r\n"
                   % (10, body[:10], len(body) - 10, body[10:]))
        got = d.responses(d.exchange(self.port, chunked, timeout=10)[0])
        status, _, plain = h.request_json(self.port, "POST", "/v1/plan", PLAN)
        self.assertEqual(got[0][0], 200, got)
        self.assertEqual(h.without_times(json.loads(got[0][2])), h.without_times(plain))
        status, _, ans = h.request_json(self.port, "POST", "/v1/plan", body, extra_headers={"Content-Encoding": "gzip"})
        self.assertEqual((status, ans["error"]["code"]), (415, "unsupported_content_encoding"))

    def test_lying_content_lengths_run_nothing(self):
        body = json.dumps(PLAN).encode()
        short = (b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: %d\r\n"
                 b"X-Request-Id: lying-long\r\n\r\n%s" % (len(body) + 100, body))
        out, seconds, closed = d.exchange(self.port, short, timeout=5, shut_write=True)
        self.assertTrue(closed)
        self.assertLess(seconds, 3)
        self.assertNotIn(b" 200 ", out[:20])
        longer = (b"POST /v1/plan HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 5\r\n"
                  b"X-Request-Id: lying-short\r\n\r\n%s" % body)
        got = d.responses(d.exchange(self.port, longer, timeout=5)[0])
        self.assertTrue(got)
        self.assertTrue(all(g[0] == 400 for g in got), got)
        self.assertNotRegex(d.log_through_marker(self.dep, self.port), r"lying-long POST /v1/plan 200")

    def test_a_thousand_headers_and_long_urls(self):
        extra = b"".join(b"X-H-%d: v\r\n" % i for i in range(200))
        got = d.responses(d.exchange(self.port, d.get("/v1/health", extra, connection=b"close"))[0])
        self.assertEqual(got[0][0], 200)
        # A thousand: refused whole by the proxy's header limit (431) or answered; never a hang or a crash.
        extra = b"".join(b"X-H-%d: v\r\n" % i for i in range(1000))
        (out, seconds, _) = d.exchange(self.port, d.get("/v1/health", extra, connection=b"close"))
        self.assertIn(int(out.split()[1]), (200, 431))
        self.assertLess(seconds, 3)
        (out, seconds, closed) = d.exchange(self.port, d.get("/v1/health?" + "a" * 100000, connection=b"close"))
        self.assertIn(int(out.split()[1]), (400, 414))
        self.assertLess(seconds, 3)
        self.health_fast()

    def test_path_traversal_finds_nothing(self):
        for path in (b"/../../../../etc/passwd", b"/v1/../../../etc/passwd", b"/%2e%2e/%2e%2e/etc/passwd",
                     b"/v1/health/../../../../etc/passwd", b"/..%2f..%2f..%2fetc%2fpasswd", b"//etc/passwd",
                     b"/web/../../../../etc/passwd", b"/catalog.sqlite", b"/roadmaps/"):
            out, _, _ = d.exchange(self.port, d.get(path, connection=b"close"))
            got = d.responses(out)
            self.assertIn(got[0][0], (400, 404), path)
            self.assertNotIn(b"root:", got[0][2])
            self.assertNotIn(b"SQLite", got[0][2])

    def test_answers_through_the_proxy_equal_roadmap_query(self):
        for i in range(6):
            req = {"start": {"id": 1000 + 37 * i}, "goal": {"id": 5000 + 11 * i}}
            status, headers, ans = h.request_json(self.port, "POST", "/v1/plan", req)
            self.assertEqual(status, 200, ans)
            code, cli = h.query_cli(self.store, "plan", req)
            self.assertEqual(h.without_times(ans), h.without_times(cli))
        status, _, ans = h.request_json(self.port, "POST", "/v1/plan", b" " * (5 << 20))
        self.assertEqual((status, ans["error"]["code"]), (413, "payload_too_large"))

    # A short load run: 32 closed-loop clients for three seconds, every answer 200 (the queue absorbs them).
    def test_short_load_run_answers_everything(self):
        statuses, lock, end = {}, threading.Lock(), time.monotonic() + 3

        def client(k):
            i = 0
            while time.monotonic() < end:
                req = {"start": {"id": (k * 7919 + i * 104729) % self.n}, "goal": {"id": (k * 15485863 + i) % self.n}}
                status = h.request_json(self.port, "POST", "/v1/plan", req, timeout=60)[0]
                with lock:
                    statuses[status] = statuses.get(status, 0) + 1
                i += 1

        threads = [threading.Thread(target=client, args=(k,)) for k in range(32)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        self.assertEqual(list(statuses), [200], statuses)
        self.assertGreater(statuses[200], 32)


class DeploymentLifecycleTest(unittest.TestCase):
    """Deployments of their own: the wait queue, drains, reloads, damaged stores, retention (slow roadmaps)."""

    @classmethod
    def setUpClass(cls):
        cls.slow_store = h.fresh_dir("hostile-slow")
        h.build_roadmap(cls.slow_store, samples=16, cube=0.04)

    def concurrent_plans(self, port, count, bodies=SLOW):
        barrier, results = threading.Barrier(count), [None] * count

        def client(k):
            barrier.wait()
            start = time.monotonic()
            try:
                status, headers, ans = h.request_json(port, "POST", "/v1/plan", bodies[k % len(bodies)], timeout=120)
                results[k] = (status, headers.get("retry-after"), ans, time.monotonic() - start)
            except OSError as e:
                results[k] = (str(e), None, None, time.monotonic() - start)

        threads = [threading.Thread(target=client, args=(k,)) for k in range(count)]
        for t in threads:
            t.start()
        return threads, results

    # Beyond the computing slots queries wait in FIFO order; only a full queue answers 503, at once.
    def test_queue_absorbs_bursts_and_a_full_queue_is_refused_at_once(self):
        dep = d.Deployment(self.slow_store, env={"THREADS": "1", "MAX_IN_FLIGHT": "1", "MAX_QUEUE": "3"})
        try:
            threads, results = self.concurrent_plans(dep.port, 10)
            h.wait_for("a plan computing", lambda: h.request_json(dep.port, "GET", "/v1/health")[2]["in_flight"] >= 1, 20)
            (status, _, health), seconds = timed(h.request_json, dep.port, "GET", "/v1/health")
            self.assertLess(seconds, 1.0, "health waited behind plans")
            for t in threads:
                t.join()
            ok = [r for r in results if r[0] == 200]
            refused = [r for r in results if r[0] == 503]
            # One computing and three waiting are answered; of the other six, those that came while the
            # queue was full are refused (a slot may free up before the last ones arrive).
            self.assertEqual(len(ok) + len(refused), 10, [r[:2] for r in results])
            self.assertGreaterEqual(len(ok), 4, [r[:2] for r in results])
            self.assertTrue(refused, [r[:2] for r in results])
            for status, retry, ans, seconds in refused:
                self.assertEqual((ans["error"]["code"], retry), ("overloaded", "1"))
                self.assertIn("queue is full", ans["error"]["message"])
                self.assertLess(seconds, 2.0, "a 503 took %.2f s" % seconds)
            self.assertLessEqual(health["queued"], 3)
            metrics = h.request(dep.port, "GET", "/metrics")[2].decode()
            self.assertIn("roadmap_queue_depth 0", metrics)
            self.assertIn('roadmap_queue_refused_total{reason="queue_full"} %d' % len(refused), metrics)
            self.assertIn("roadmap_queue_wait_seconds_count %d" % len(ok), metrics)
        finally:
            self.assertEqual(dep.stop(), 0)

    def test_an_expired_wait_is_a_503(self):
        dep = d.Deployment(self.slow_store, env={"THREADS": "1", "MAX_IN_FLIGHT": "1", "MAX_QUEUE": "8",
                                                  "QUEUE_TIMEOUT_MS": "150"})
        try:
            threads, results = self.concurrent_plans(dep.port, 4)
            for t in threads:
                t.join()
            statuses = sorted(r[0] for r in results)
            self.assertEqual(statuses[0], 200, results)
            expired = [r for r in results if r[0] == 503]
            self.assertTrue(expired, "three queries waited behind a half-second one with a 150 ms wait limit")
            for r in expired:
                self.assertIn("in the queue", r[2]["error"]["message"])
                self.assertLess(r[3], 1.5)
            metrics = h.request(dep.port, "GET", "/metrics")[2].decode()
            self.assertIn('roadmap_queue_refused_total{reason="wait_expired"} %d' % len(expired), metrics)
        finally:
            dep.stop()

    # SIGTERM with 16 queries in flight or queued: every one answered, exit 0, the port closed.
    def test_sigterm_drains_everything_in_flight(self):
        dep = d.Deployment(self.slow_store, env={"THREADS": "1", "MAX_IN_FLIGHT": "4"})
        threads, results = self.concurrent_plans(dep.port, 16, [SLOW[0]])
        deadline, seen = time.time() + 20, 0
        # Some may still wait in nginx for an upstream connection; at least the computing slots are full.
        while time.time() < deadline and seen < 4:
            health = h.request_json(dep.port, "GET", "/v1/health")[2]
            seen = health["in_flight"] + health.get("queued", 0)
            time.sleep(0.01)
        self.assertGreaterEqual(seen, 4, "the computing slots must be busy when SIGTERM arrives: %s" % (results,))
        dep.signal(signal.SIGTERM)
        for t in threads:
            t.join()
        self.assertEqual(dep.proc.wait(60), 0, dep.log_text())
        dep.log.close()
        self.assertEqual([(r[0], r[2]["status"]) for r in results], [(200, "ok")] * 16)
        with self.assertRaises(OSError):
            h.request(dep.port, "GET", "/v1/health", timeout=2)

    # SIGHUP under load switches to a newly built roadmap and loses no request.
    def test_sighup_reload_under_load_loses_nothing(self):
        store = h.fresh_dir("hostile-reload")
        first = h.build_roadmap(store, samples=8)
        dep = d.Deployment(store)
        try:
            stop, results = threading.Event(), []

            def client(k):
                i = 0
                while not stop.is_set():
                    req = {"start": {"id": (k * 31 + i) % 1000}, "goal": {"id": (k * 97 + 7 * i) % 4000}}
                    results.append(h.request_json(dep.port, "POST", "/v1/plan", req, timeout=30)[0])
                    i += 1

            threads = [threading.Thread(target=client, args=(k,)) for k in range(4)]
            for t in threads:
                t.start()
            second = h.build_roadmap(store, samples=9)
            dep.signal(signal.SIGHUP)
            h.wait_for("the new roadmap", lambda: h.request_json(dep.port, "GET", "/v1/health")[2]["roadmap"] == second["id"],
                       20)
            answered = len(results)
            h.wait_for("answers after the reload", lambda: len(results) >= answered + 8, 60)
            stop.set()
            for t in threads:
                t.join()
            self.assertNotEqual(first["id"], second["id"])
            self.assertEqual(h.request_json(dep.port, "GET", "/v1/health")[2]["roadmap"], second["id"])
            self.assertEqual(set(results), {200})
            self.assertGreater(len(results), 20)
        finally:
            self.assertEqual(dep.stop(), 0)

    # A damaged store is an error, never a crash: ids out of range with --no-verify, or changed after load.
    def test_damaged_shards_are_errors_never_crashes(self):
        store = h.fresh_dir("hostile-damaged")
        h.build_roadmap(store, samples=8)
        for path in h.shard_files(store):
            h.overwrite_ids(path)
        dep = d.Deployment(store, args=["--no-verify"])
        try:
            for k in range(6):
                req = {"start": {"id": 37 * k}, "goal": {"id": 30000 - 113 * k}}
                status, _, ans = h.request_json(dep.port, "POST", "/v1/plan", req)
                self.assertEqual((status, ans.get("error", {}).get("code")), (500, "store_damaged"), ans)
                self.assertIn("beyond the roadmap's", ans["error"]["message"])
            self.assertEqual(h.request(dep.port, "GET", "/v1/health")[0], 200)
            self.assertTrue(dep.alive())
        finally:
            self.assertEqual(dep.stop(), 0)

        store = h.fresh_dir("hostile-changed")
        h.build_roadmap(store, samples=8)
        dep = d.Deployment(store)  # verified at load, then changed under the mapping
        try:
            status, _, ans = h.request_json(dep.port, "POST", "/v1/plan", {"start": {"id": 5}, "goal": {"id": 3000}})
            self.assertEqual(status, 200, ans)
            files = h.shard_files(store)
            overwrite_offsets(files[0])
            for path in files[1:]:
                h.overwrite_ids(path)
            codes = set()
            for k in range(8):
                req = {"start": {"id": 61 * k}, "goal": {"id": 4000 - 71 * k}}
                status, _, ans = h.request_json(dep.port, "POST", "/v1/plan", req)
                codes.add((status, ans.get("error", {}).get("code")))
            self.assertIn((500, "store_damaged"), codes)
            self.assertTrue(codes <= {(500, "store_damaged"), (200, None)}, codes)
            self.assertEqual(h.request(dep.port, "GET", "/v1/health")[0], 200)
            self.assertTrue(dep.alive())
        finally:
            self.assertEqual(dep.stop(), 0)


class StoreMaintenanceTest(unittest.TestCase):
    """The builder recovers a corrupt catalog and keeps the store from filling the disk."""

    def build(self, store, *args, samples=8):
        return subprocess.run([h.BUILD, "--out", store, "--samples", str(samples), "--cube", "0.05"] + list(args),
                              capture_output=True, text=True, timeout=120)

    def listing(self, store):
        out = subprocess.run([h.BUILD, "--out", store, "--list", "--json"], capture_output=True, text=True, timeout=30)
        self.assertEqual(out.returncode, 0, out.stderr)
        return json.loads(out.stdout)

    def test_a_corrupt_catalog_is_moved_aside_and_rebuilt_from_verified_shards(self):
        store = h.fresh_dir("hostile-catalog")
        first = h.build_roadmap(store, samples=8)
        second = h.build_roadmap(store, samples=9)
        # The second roadmap's directory gets a flipped byte: it must not be recovered.
        victim = [p for p in h.shard_files(store) if second["id"] in p][0]
        with open(victim, "r+b") as f:
            f.seek(200)
            byte = f.read(1)
            f.seek(200)
            f.write(bytes([byte[0] ^ 0x40]))
        with open(os.path.join(store, "catalog.sqlite"), "wb") as f:
            f.write(b"this is not a database" * 100)
        out = self.build(store, samples=10)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn("moved aside", out.stderr)
        self.assertIn(first["id"], out.stderr)
        self.assertTrue([f for f in os.listdir(store) if f.startswith("catalog.sqlite.corrupt-")])
        rows = {r["id"]: r for r in self.listing(store)["roadmaps"]}
        self.assertEqual(rows[first["id"]]["status"], "complete")
        self.assertNotEqual(rows.get(second["id"], {}).get("status"), "complete")
        complete = [r for r in rows.values() if r["status"] == "complete"]
        self.assertEqual(len(complete), 2)
        # The recovered roadmap is served as it was built.
        code, fk = h.query_cli(store, "fk", {"config": {"id": 77}})
        self.assertEqual(code, 0, fk)

    def test_retention_keeps_the_newest_and_never_breaks_a_serving_server(self):
        store = h.fresh_dir("hostile-keep")
        first = h.build_roadmap(store, samples=8)
        dep = d.Deployment(store)
        try:
            before = h.request_json(dep.port, "POST", "/v1/plan", PLAN_SMALL)
            self.assertEqual(before[0], 200, before)
            ids = [first["id"]]
            for samples in (9, 10, 8):
                out = self.build(store, "--keep", "2", "--json", samples=samples)
                self.assertEqual(out.returncode, 0, out.stderr)
                ids.append(json.loads(out.stdout)["id"])
            rows = {r["id"]: r["status"] for r in self.listing(store)["roadmaps"]}
            self.assertEqual({i for i, s in rows.items() if s == "complete"}, set(ids[-2:]))
            self.assertEqual(rows[ids[0]], "removed")
            self.assertEqual(rows[ids[1]], "removed")
            dirs = os.listdir(os.path.join(store, "roadmaps"))
            self.assertEqual(sorted(x for x in dirs if not x.startswith(".")), sorted(ids[-2:]))
            # The server still maps the removed first roadmap and answers from it as before.
            after = h.request_json(dep.port, "POST", "/v1/plan", PLAN_SMALL)
            self.assertEqual(h.without_times(after[2]), h.without_times(before[2]))
            dep.signal(signal.SIGHUP)
            deadline = time.time() + 20
            while time.time() < deadline and h.request_json(dep.port, "GET", "/v1/health")[2]["roadmap"] != ids[-1]:
                time.sleep(0.05)
            self.assertEqual(h.request_json(dep.port, "GET", "/v1/health")[2]["roadmap"], ids[-1])
        finally:
            self.assertEqual(dep.stop(), 0)
        # --keep 1 keeps only the newest; the default (2) never removes the newest.
        out = self.build(store, "--keep", "1", samples=9)
        self.assertEqual(out.returncode, 0, out.stderr)
        complete = [r for r in self.listing(store)["roadmaps"] if r["status"] == "complete"]
        self.assertEqual(len(complete), 1)
        out = self.build(store, "--keep", "0")
        self.assertNotEqual(out.returncode, 0)
        self.assertIn("--keep", out.stderr)


PLAN_SMALL = {"start": {"id": 100}, "goal": {"id": 3000}}

if __name__ == "__main__":
    unittest.main(verbosity=2)
