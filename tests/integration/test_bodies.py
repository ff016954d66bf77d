"""Request bodies through the default deployment (scripts/serve.sh): slow bodies are cut off, scene uploads
and large bodies at once are counted, and what nginx keeps of them stays bounded (docs/deployment.md).
Every test is bounded in time."""
import json
import os
import select
import socket
import time
import unittest

import deployment as d
import harness as h

PLAN = {"start": {"id": 1}, "goal": {"id": 200}}
SCENE = json.dumps({"obstacles": [{"type": "sphere", "center": [0.0, 0.0, 0.5], "radius": 0.01}]})
BODY_TIMEOUT_S = 5


def connect(source="127.0.0.1", port=None):
    s = socket.socket()
    s.bind((source, 0))
    s.settimeout(5)
    s.connect(("127.0.0.1", port))
    return s


def head(method, path, length):
    return (b"%s %s HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: %d\r\n\r\n"
            % (method, path.encode(), length))


def partial(port, method, path, length, source="127.0.0.1", sent=None):
    """A request whose body stops short of its Content-Length: `sent` (bytes), else all but 1000 bytes of spaces."""
    s = connect(source, port)
    s.sendall(head(method, path, length) + (b" " * (length - 1000) if sent is None else sent))
    return s


def refused(port, path, length, sent, source="127.0.0.1"):
    s = partial(port, b"PUT", path, length, source, sent)
    try:
        return answer(s, 3)
    finally:
        s.close()


def answer(s, timeout):
    """The status and JSON body of the answer on `s`, read until the body is whole or `timeout` passes."""
    s.settimeout(timeout)
    data = b""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        got = d.responses(data)
        if got and len(got[0][2]) == int(got[0][1].get("content-length", "0")):
            return got[0][0], json.loads(got[0][2])
        try:
            chunk = s.recv(65536)
        except (socket.timeout, ConnectionResetError):
            break
        if not chunk:
            break
        data += chunk
    got = d.responses(data)
    return (got[0][0], json.loads(got[0][2])) if got else (None, data)


class SlowBodyTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.store = h.fresh_dir("bodies")
        h.build_roadmap(cls.store)
        cls.dep = d.Deployment(cls.store, env={"SCENE_UPLOADS": "3", "SCENE_UPLOADS_PER_CLIENT": "2",
                                               "LARGE_BODIES_PER_CLIENT": "5"})
        cls.port = cls.dep.port

    @classmethod
    def tearDownClass(cls):
        cls.dep.stop()

    def plan_answers(self):
        (status, _, ans), seconds = timed(h.request_json, self.port, "POST", "/v1/plan", PLAN, timeout=10)
        self.assertEqual((status, ans.get("status")), (200, "ok"), ans)
        self.assertLess(seconds, 3)

    def test_bodies_that_pause_longer_than_the_body_timeout_are_closed(self):
        # Sent almost whole, then one byte every 6 s: that pause is longer than the body timeout.
        socks = [partial(self.port, b"PUT", "/v1/scenes/slow%d" % k, 1 << 20) for k in range(2)]
        socks += [partial(self.port, b"POST", "/v1/plan", 200000) for _ in range(4)]
        start = time.monotonic()
        closed, next_byte = {}, start + 6
        while len(closed) < len(socks) and time.monotonic() - start < BODY_TIMEOUT_S + 4:
            open_socks = [s for s in socks if s not in closed]
            if time.monotonic() >= next_byte:
                for s in open_socks:
                    try:
                        s.send(b" ")
                    except OSError:
                        closed[s] = time.monotonic() - start
                next_byte += 6
            for s in select.select(open_socks, [], [], 0.2)[0]:
                try:
                    self.assertEqual(s.recv(65536), b"", "an answer to a body that never ended")
                except OSError:
                    pass
                closed[s] = time.monotonic() - start
        for s in socks:
            s.close()
        self.assertEqual(len(closed), len(socks), "connections still open after %.1f s" % (time.monotonic() - start))
        self.assertLess(max(closed.values()), BODY_TIMEOUT_S + 3)
        self.plan_answers()

    def test_one_scene_upload_beyond_the_counts_is_refused_at_once_and_plans_answer(self):
        body = SCENE.encode()
        held = [partial(self.port, b"PUT", "/v1/scenes/held%d" % k, len(body), sent=body[:10]) for k in range(2)]
        self.plan_answers()
        over, seconds = timed(refused, self.port, "/v1/scenes/over", len(body), body[:10])
        self.assertEqual(over[0], 429, over)
        self.assertEqual(over[1]["error"]["code"], "too_many_uploads")
        self.assertLess(seconds, 2)
        # Another address has its own count, within the count of all uploads (3).
        held.append(partial(self.port, b"PUT", "/v1/scenes/held2", len(body), source="127.0.0.2", sent=body[:10]))
        self.plan_answers()
        over = refused(self.port, "/v1/scenes/over", len(body), body[:10], source="127.0.0.3")
        self.assertEqual((over[0], over[1]["error"]["code"]), (429, "too_many_uploads"), over)
        status, _, listing = h.request_json(self.port, "GET", "/v1/scenes")  # not an upload: not counted
        self.assertEqual(status, 200, listing)
        for s in held:  # the held uploads were let through: they end as uploads
            s.sendall(body[10:])
            self.assertIn(answer(s, 10)[0], (200, 201))
            s.close()
        s = partial(self.port, b"PUT", "/v1/scenes/after", len(body), sent=body)
        self.assertIn(answer(s, 10)[0], (200, 201))
        s.close()

    def test_one_large_body_beyond_the_count_of_its_address_is_refused_at_once(self):
        held = [partial(self.port, b"POST", "/v1/plan", 200000, source="127.0.0.9") for _ in range(5)]
        small = partial(self.port, b"POST", "/v1/plan", 50000, source="127.0.0.9")  # under 60,000: not counted
        self.plan_answers()
        s = partial(self.port, b"POST", "/v1/plan", 200000, source="127.0.0.9", sent=b"")
        (status, ans), seconds = timed(answer, s, 3)
        s.close()
        self.assertEqual(status, 429, ans)
        self.assertEqual(ans["error"]["code"], "too_many_connections")
        self.assertLess(seconds, 2)
        small.sendall(b" " * 1000)  # the small body, whole, reached the server (which refuses its spaces)
        self.assertEqual(answer(small, 10)[1]["error"]["code"], "malformed_json")
        for s in held + [small]:
            s.close()

    def test_a_scene_body_over_16_mib_is_refused_before_it_is_sent(self):
        s = connect(port=self.port)
        s.sendall(head(b"PUT", "/v1/scenes/huge", (16 << 20) + 1))
        status, ans = answer(s, 3)
        s.close()
        self.assertEqual(status, 413, ans)
        self.assertEqual(ans["error"]["code"], "payload_too_large")

    def test_bodies_nginx_holds_are_files_gone_when_the_connection_is(self):
        s = partial(self.port, b"POST", "/v1/plan", 3 << 20)
        nginx = self.dep.nginx_pid()
        workers = [int(p) for p in os.popen("ps -o pid= --ppid %d" % nginx).read().split()]

        def held_body_files():
            n = 0
            for pid in workers:
                fd_dir = "/proc/%d/fd" % pid
                for fd in os.listdir(fd_dir):
                    try:
                        n += "/body/" in os.readlink(os.path.join(fd_dir, fd))
                    except OSError:
                        pass
            return n

        deadline = time.monotonic() + 5
        while held_body_files() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertGreater(held_body_files(), 0, "a 3 MB body waits in a file, not in memory")
        s.close()
        deadline = time.monotonic() + 5
        while held_body_files() and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertEqual(held_body_files(), 0)


def timed(fn, *args, **kw):
    start = time.monotonic()
    out = fn(*args, **kw)
    return out, time.monotonic() - start


if __name__ == "__main__":
    unittest.main()
