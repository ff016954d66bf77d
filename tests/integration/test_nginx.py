"""docker/nginx.conf for real: Debian's nginx on loopback in front of two roadmap-server replicas."""
import json
import os
import re
import shutil
import socket
import subprocess
import time
import unittest

import harness as h

NGINX = shutil.which("nginx") or "/usr/sbin/nginx"
CONF = os.path.join(os.path.dirname(__file__), "..", "..", "docker", "nginx.conf")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class NginxTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.store = h.fresh_dir("nginx")
        h.build_roadmap(cls.store)
        cls.replicas = [h.Server(cls.store), h.Server(cls.store)]
        cls.tmp = h.fresh_dir("nginx-prefix")
        os.chmod(cls.tmp, 0o777)  # nginx workers run as an unprivileged user
        cls.port = free_port()
        conf = open(CONF).read()
        conf = conf.replace("server replica-1:8080", "server 127.0.0.1:%d" % cls.replicas[0].port)
        conf = conf.replace("server replica-2:8080", "server 127.0.0.1:%d" % cls.replicas[1].port)
        conf = conf.replace("listen 8080;", "listen 127.0.0.1:%d;" % cls.port)
        conf = conf.replace("/tmp/nginx-roadmap", os.path.join(cls.tmp, "nginx"))
        path = os.path.join(cls.tmp, "nginx.conf")
        open(path, "w").write(conf)
        cls.nginx_log = open(os.path.join(cls.tmp, "nginx.log"), "w")
        cls.nginx = subprocess.Popen([NGINX, "-p", cls.tmp, "-c", path, "-g", "daemon off;"],
                                     stdout=cls.nginx_log, stderr=cls.nginx_log)
        deadline = time.time() + 20
        while time.time() < deadline:
            try:
                if h.request(cls.port, "GET", "/v1/health")[0] == 200:
                    break
            except OSError:
                time.sleep(0.05)
        else:
            raise RuntimeError("nginx did not come up: " + open(os.path.join(cls.tmp, "nginx.log")).read())

    @classmethod
    def tearDownClass(cls):
        cls.nginx.terminate()
        cls.nginx.wait(10)
        cls.nginx_log.close()
        for r in cls.replicas:
            r.stop()

    def test_queries_pass_through_and_both_replicas_serve(self):
        upstreams, n = set(), 0
        for i in range(24):
            req = {"start": {"id": 1000 + 37 * i}, "goal": {"id": 5000 + 11 * i}}
            status, headers, ans = h.request_json(self.port, "POST", "/v1/plan", req)
            self.assertEqual(status, 200, ans)
            code, cli = h.query_cli(self.store, "plan", req)
            self.assertEqual(h.without_times(ans), h.without_times(cli))
            upstreams.add(headers["x-upstream"])
            n += 1
        self.assertEqual(upstreams, {"127.0.0.1:%d" % r.port for r in self.replicas})
        for r in self.replicas:
            self.assertRegex(r.log_text(), r"POST /v1/plan 200")

    def test_limits_hold_at_the_proxy(self):
        status, _, _ = h.request(self.port, "POST", "/v1/plan", b" " * (5 << 20))
        self.assertEqual(status, 413)
        status, _, ans = h.request_json(self.port, "POST", "/v1/plan", b"{}", content_type="text/plain")
        self.assertEqual((status, ans["error"]["code"]), (415, "unsupported_media_type"))
        status, _, ans = h.request_json(self.port, "POST", "/v1/plan", b"{}", extra_headers={"Content-Encoding": "gzip"})
        self.assertEqual((status, ans["error"]["code"]), (415, "unsupported_content_encoding"))
        # A header block beyond large_client_header_buffers is refused by nginx itself.
        status, _, _ = h.request(self.port, "GET", "/v1/health", extra_headers={"X-Big": "a" * 20000})
        self.assertIn(status, (400, 431, 494))


if __name__ == "__main__":
    unittest.main(verbosity=2)
