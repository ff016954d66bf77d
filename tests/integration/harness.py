"""Helpers for the integration tests: small roadmaps, real server processes, raw HTTP (http_wire.py)."""
import json
import math
import os
import random
import re
import signal
import struct
import subprocess
import time
import unittest

from http_wire import free_port, raw, request, request_json, wait_for  # noqa: F401 (the tests use them as h.*)

BIN = os.environ["ROADMAP_BIN"]            # build directory holding builder/ and server/
SCRATCH = os.environ["ROADMAP_SCRATCH"]    # a scratch directory of the build tree
SCHEMAS = os.environ["ROADMAP_SCHEMAS"]    # schema/http of the source tree

BUILD = os.path.join(BIN, "builder", "roadmap-build")
SERVER = os.path.join(BIN, "server", "roadmap-server")
QUERY = os.path.join(BIN, "server", "roadmap-query")


def fresh_dir(name):
    path = os.path.join(SCRATCH, "%s-%d" % (name, os.getpid()))
    subprocess.run(["rm", "-rf", path], check=True)
    os.makedirs(path)
    return path


def build_roadmap(store, samples=10, cube=0.05):
    out = subprocess.run([BUILD, "--out", store, "--samples", str(samples), "--cube", str(cube), "--json"],
                         check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


class Server:
    """A roadmap-server process on a free loopback port."""

    def __init__(self, store, *extra, log_dir=None, binary=SERVER, ready_headers=None):
        # log_dir: where the log goes when the store is read-only (default: the store itself)
        # ready_headers: sent with the health polls (a token, when health needs one)
        self.log_path = os.path.join(log_dir or store, "server-%d.log" % time.monotonic_ns())
        self.log = open(self.log_path, "w")
        self.proc = subprocess.Popen([binary, "--data", store, "--port", "0"] + list(extra),
                                     stdout=self.log, stderr=self.log)
        self.port = None
        deadline = time.time() + 30
        while time.time() < deadline and self.port is None:
            m = re.search(r"listening on 127\.0\.0\.1:(\d+)", self.log_text())
            if m:
                self.port = int(m.group(1))
            elif self.proc.poll() is not None:
                raise RuntimeError("server exited: " + self.log_text())
            time.sleep(0.02)
        while time.time() < deadline:
            try:
                if request(self.port, "GET", "/v1/health", extra_headers=ready_headers)[0] == 200:
                    return
            except OSError:
                pass
            time.sleep(0.05)
        raise RuntimeError("server not ready: " + self.log_text())

    def log_text(self):
        with open(self.log_path) as f:
            return f.read()

    def signal(self, sig):
        self.proc.send_signal(sig)

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        return self.proc.returncode


class ServerTestCase(unittest.TestCase):
    """A suite on one roadmap-server over a small roadmap built for it: cls.dir (a fresh scratch directory named
    SCRATCH), cls.store inside it, cls.summary, cls.n configurations, cls.server on cls.port."""

    SCRATCH = None

    @classmethod
    def server_args(cls):
        """The server's flags, asked once the store exists (a suite may write files there first)."""
        return ()

    @classmethod
    def setUpClass(cls):
        cls.dir = fresh_dir(cls.SCRATCH)
        cls.store = os.path.join(cls.dir, "store")
        cls.summary = build_roadmap(cls.store)
        cls.n = cls.summary["configurations"]
        cls.server = Server(cls.store, *cls.server_args())
        cls.port = cls.server.port
        cls.url = "http://127.0.0.1:%d" % cls.port

    @classmethod
    def tearDownClass(cls):
        cls.server.stop()


def path_query(port, summary, seed=3, tries=100):
    """A plan request between two configurations by id whose answer (refine "cubes") has four waypoints or more."""
    rng = random.Random(seed)
    n = summary["configurations"]
    for _ in range(tries):
        req = {"start": {"id": rng.randrange(n)}, "goal": {"id": rng.randrange(n)}}
        status, _, ans = request_json(port, "POST", "/v1/plan", dict(req, options={"refine": "cubes"}))
        if status == 200 and ans["status"] == "ok" and len(ans["waypoints"]) >= 4:
            return req
    raise AssertionError("no query with a path of four waypoints in %d tries" % tries)


def query_cli(store, endpoint, body):
    out = subprocess.run([QUERY, "--data", store, "--endpoint", endpoint, "--no-verify"],
                         input=json.dumps(body), capture_output=True, text=True)
    return out.returncode, json.loads(out.stdout)


def without_times(answer):
    a = json.loads(json.dumps(answer))
    a.get("stats", {}).pop("time_ms", None)
    a.get("stats", {}).pop("refine_ms", None)
    return a


_schema_store = None


def validate(instance, name):
    """Validates `instance` against schema/http/<name>, resolving $refs among the project's schemas."""
    global _schema_store
    import glob
    import jsonschema
    if _schema_store is None:
        _schema_store = {}
        for path in glob.glob(os.path.join(SCHEMAS, "*.json")):
            with open(path) as f:
                s = json.load(f)
            _schema_store[s["$id"]] = s
    schema = _schema_store[name]
    resolver = jsonschema.RefResolver(base_uri=name, referrer=schema, store=_schema_store)
    jsonschema.Draft7Validator(schema, resolver=resolver).validate(instance)


def sphere_cloud(center, radius, n, digits=None):
    """n points spread evenly over a sphere (golden-angle spiral), optionally rounded to `digits`."""
    golden = math.pi * (3 - math.sqrt(5))
    out = []
    for k in range(n):
        z = 1 - (2 * k + 1) / n
        r = math.sqrt(max(0.0, 1 - z * z))
        p = [center[0] + radius * r * math.cos(golden * k), center[1] + radius * r * math.sin(golden * k),
             center[2] + radius * z]
        out.append([round(x, digits) for x in p] if digits is not None else p)
    return out


# Shards of a store, for the tests that damage them.
def shard_files(store):
    out = []
    for root, _, files in os.walk(os.path.join(store, "roadmaps")):
        out += [os.path.join(root, f) for f in files if f.startswith("shard-")]
    return sorted(out)


def overwrite_ids(path, value=0xFFFFFFFF):
    """Every configuration id of a shard file replaced by `value`, in place (layout: schema/roadmap_format.md)."""
    with open(path, "r+b") as f:
        head = f.read(128)
        id_count, = struct.unpack_from("<Q", head, 72)
        ids_offset, = struct.unpack_from("<Q", head, 88)
        f.seek(ids_offset)
        f.write(struct.pack("<I", value) * id_count)
