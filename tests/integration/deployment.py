"""The default deployment (scripts/serve.sh: nginx in front of roadmap-server) as a test fixture, and raw sockets.

HOSTILE_BARE_BUILD=<build dir> runs the bare roadmap-server of that build instead, on the given port, as
scripts/run.sh did before the hardened deployment existed: for checking that the hostile tests fail there.
"""
import itertools
import os
import re
import signal
import socket
import subprocess
import time

import harness as h
from http_wire import free_port, parse_head

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SERVE = os.path.join(ROOT, "scripts", "serve.sh")
BARE_BUILD = os.environ.get("HOSTILE_BARE_BUILD")


def rss_kb(pid):
    with open("/proc/%d/status" % pid) as f:
        return int(re.search(r"VmRSS:\s+(\d+)", f.read()).group(1))


class Deployment:
    """scripts/serve.sh on a free loopback port; `env` sets its variables, `args` go to roadmap-server."""

    def __init__(self, store, env=None, args=(), port=None, wait=True):
        self.store = store
        self.port = port or free_port()
        self.log_path = os.path.join(store, "deploy-%d.log" % time.monotonic_ns())
        self.log = open(self.log_path, "w")
        if BARE_BUILD:
            env = dict(env or {})
            cmd = [os.path.join(BARE_BUILD, "server", "roadmap-server"), "--data", store, "--host", "127.0.0.1",
                   "--port", str(self.port)]
            for var, flag in (("THREADS", "--threads"), ("MAX_IN_FLIGHT", "--max-in-flight")):
                if var in env:
                    cmd += [flag, env[var]]
            self.proc = subprocess.Popen(cmd + list(args), stdout=self.log, stderr=self.log)
        else:
            full_env = dict(os.environ, BUILD=h.BIN, DATA=store, HOST="127.0.0.1", PORT=str(self.port))
            full_env.update(env or {})
            self.proc = subprocess.Popen([SERVE] + list(args), stdout=self.log, stderr=self.log, env=full_env)
        if wait:
            self.wait_ready()

    def wait_ready(self, timeout=30):
        deadline = time.time() + timeout
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError("deployment exited: " + self.log_text())
            try:
                if h.request(self.port, "GET", "/v1/health", timeout=2)[0] == 200:
                    return
            except (OSError, IndexError, ValueError):
                pass
            time.sleep(0.05)
        raise RuntimeError("deployment not ready: " + self.log_text())

    def server_pid(self):
        if BARE_BUILD:
            return self.proc.pid
        return int(re.search(r"\(pids (\d+), (\d+)\)", self.log_text()).group(2))

    def nginx_pid(self):
        return None if BARE_BUILD else int(re.search(r"\(pids (\d+), (\d+)\)", self.log_text()).group(1))

    def upstream_port(self):
        if BARE_BUILD:
            return self.port
        return int(re.search(r"roadmap-server on 127\.0\.0\.1:(\d+)", self.log_text()).group(1))

    def rss_kb(self):
        """Resident memory of the server and of nginx's processes (master and workers)."""
        total = rss_kb(self.server_pid())
        if not BARE_BUILD:
            master = self.nginx_pid()
            out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(master)], capture_output=True, text=True)
            for pid in [master] + [int(p) for p in out.stdout.split()]:
                try:
                    total += rss_kb(pid)
                except (OSError, AttributeError):
                    pass
        return total

    def alive(self):
        return self.proc.poll() is None

    def log_text(self):
        with open(self.log_path, errors="replace") as f:
            return f.read()

    def signal(self, sig):
        self.proc.send_signal(sig)

    def stop(self, timeout=30):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        return self.proc.returncode


MARKS = itertools.count()


def log_through_marker(dep, port, timeout=10):
    """The log of `dep` (a Deployment or a Server) once a request sent now shows in it: requests are logged as they
    are answered, so the lines of those answered before are there too."""
    mark = "mark-%d-%d" % (os.getpid(), next(MARKS))
    h.request(port, "GET", "/v1/health", extra_headers={"X-Request-Id": mark})

    def logged():
        text = dep.log_text()
        return text if mark in text else None
    return h.wait_for("request %s in the log" % mark, logged, timeout)


def exchange(port, data, timeout=5.0, shut_write=False):
    """Sends raw bytes and reads until the peer closes or `timeout` passes. Returns (bytes, seconds, closed)."""
    start = time.monotonic()
    chunks, closed = [], False
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        try:
            s.sendall(data)
            if shut_write:
                s.shutdown(socket.SHUT_WR)
        except (BrokenPipeError, ConnectionResetError):
            pass
        while True:
            left = timeout - (time.monotonic() - start)
            if left <= 0:
                break
            s.settimeout(left)
            try:
                b = s.recv(65536)
            except socket.timeout:
                break
            except ConnectionResetError:
                closed = True
                break
            if not b:
                closed = True
                break
            chunks.append(b)
    return b"".join(chunks), time.monotonic() - start, closed


def responses(data, head_only=()):
    """Splits the bytes of consecutive HTTP responses into (status, headers, body) triples.
    `head_only` holds the indexes of responses to HEAD requests (headers but no body)."""
    out = []
    while data:
        head, sep, rest = data.partition(b"\r\n\r\n")
        if not sep:
            break
        status, headers = parse_head(head)
        n = 0 if len(out) in head_only else int(headers.get("content-length", "0"))
        out.append((status, headers, rest[:n]))
        data = rest[n:]
    return out


def post(path, body, extra=b"", connection=b"keep-alive"):
    if isinstance(body, str):
        body = body.encode()
    return (b"POST %s HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\nContent-Length: %d\r\n"
            b"Connection: %s\r\n%s\r\n%s" % (path.encode() if isinstance(path, str) else path, len(body), connection,
                                              extra, body))


def get(path, extra=b"", method=b"GET", connection=b"keep-alive"):
    return b"%s %s HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: %s\r\n%s\r\n" % (
        method, path.encode() if isinstance(path, str) else path, connection, extra)
