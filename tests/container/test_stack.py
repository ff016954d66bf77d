#!/usr/bin/env python3
"""The Swarm stack for real (docs/spec.md 12.5, docs/deployment.md): the image built the fast way, docker/stack.yaml
deployed with two replicas on a small roadmap, 32 clients planning through the edge while (a) one replica's
container is killed and (b) a new roadmap version is built by the stack's build job and rolled out. Asserts no
answer other than 200 and no failed connection, the new roadmap served by every replica at the end, the fleet
job's one roadmap per description, read-only store mounts, a non-root user and no compiler or npm in the image.
Prints p99 and throughput. Exits 77 (skipped) when no docker engine can run here.
  ROADMAP_BIN=build ROADMAP_SCRATCH=/tmp/x python3 tests/container/test_stack.py
"""
import json
import os
import random
import subprocess
import sys
import threading
import time

from engine import Engine, Stack, Unavailable, docker

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "integration"))
import http_wire  # noqa: E402
from http_wire import free_port, request  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ["ROADMAP_BIN"]
SCRATCH = os.environ["ROADMAP_SCRATCH"]
IMAGE = "continuum-roadmap:container-test"
NAME = "roadmaptest%d" % os.getpid()  # its volumes name this run's store directories
CLIENTS = 32
ROADMAP_UID = 10001  # the image's user
V1_FLAGS = "--samples 8 --cube 0.05"
V2_FLAGS = "--samples 8 --cube 0.04"  # same configurations, other cubes: another fingerprint


T0 = time.monotonic()


def log(*args):
    print("container: %5.1f s:" % (time.monotonic() - T0), *args, flush=True)


def container_health(cid):
    """The /v1/health answer of the replica in container `cid`, asked inside it (not through the edge)."""
    script = "exec 3<>/dev/tcp/127.0.0.1/8080; printf 'GET /v1/health HTTP/1.0\\r\\n\\r\\n' >&3; cat <&3"
    out = docker("exec", cid, "bash", "-c", script, check=False)
    body = out.partition("\r\n\r\n")[2] or out.partition("\n\n")[2]
    try:
        return json.loads(body)
    except ValueError:
        return {}


def healthy_replicas(stack, n):
    cids = stack.running_containers("server")
    if len(cids) != n:
        return None
    states = [docker("inspect", "--format", "{{.State.Health.Status}}", c, check=False) for c in cids]
    return cids if all(s == "healthy" for s in states) else None


def wait_for(what, condition, timeout):
    return http_wire.wait_for(what, condition, timeout, every=0.5)  # each poll asks the docker engine


def edge_ready(port):
    try:
        status, _, body = request(port, "GET", "/v1/health", timeout=3)
        return status == 200 and json.loads(body)["ready"]
    except (OSError, ValueError, IndexError):
        return False


class Load:
    """CLIENTS closed-loop plan clients through the edge until stop(); every answer and failure recorded."""

    def __init__(self, port, n_configs, make_body=None):
        self.port, self.n_configs = port, n_configs
        self.make_body = make_body or self.plan_between_ids
        self.lock = threading.Lock()
        self.latencies, self.statuses, self.errors = [], {}, []
        self.running = True
        self.threads = [threading.Thread(target=self.client, args=(k,)) for k in range(CLIENTS)]
        self.t0 = time.monotonic()
        for t in self.threads:
            t.start()

    def client(self, k):
        rng = random.Random(k)
        while self.running:
            body = self.make_body(rng)
            t = time.monotonic()
            try:
                status = request(self.port, "POST", "/v1/plan", body, timeout=60)[0]
            except OSError as e:
                with self.lock:
                    self.errors.append("%s: %s" % (type(e).__name__, e))
                continue
            with self.lock:
                self.latencies.append(time.monotonic() - t)
                self.statuses[status] = self.statuses.get(status, 0) + 1

    def wait_answers(self, more, timeout=120):
        """Until `more` answers beyond those so far have come (the load has run through what came before)."""
        with self.lock:
            target = len(self.latencies) + more
        http_wire.wait_for("%d more answers" % more, lambda: len(self.latencies) >= target, timeout)

    def plan_between_ids(self, rng):
        return {"start": {"id": rng.randrange(self.n_configs)}, "goal": {"id": rng.randrange(self.n_configs)},
                "options": {"refine": "none"}}

    def stop(self):
        self.running = False
        for t in self.threads:
            t.join()
        self.seconds = time.monotonic() - self.t0

    def p99_ms(self):
        v = sorted(self.latencies)
        return 1000 * v[min(len(v) - 1, int(0.99 * (len(v) - 1) + 0.5))] if v else float("nan")


def store_dirs():
    base = os.path.join(SCRATCH, "container-%d" % os.getpid())
    subprocess.run(["rm", "-rf", base], check=True)
    dirs = [os.path.join(base, d) for d in ("store", "fleet")]
    for d in dirs:
        os.makedirs(d)
        os.chown(d, ROADMAP_UID, -1)  # the jobs run as the image's user
    return base, dirs


def listed(store):
    out = subprocess.run([os.path.join(BIN, "builder", "roadmap-build"), "--out", store, "--list", "--json"],
                         check=True, capture_output=True, text=True)
    return [r for r in json.loads(out.stdout)["roadmaps"] if r["status"] == "complete"]


def check_image():
    tools = docker("run", "--rm", "--entrypoint", "bash", IMAGE, "-c",
                   "id -u; for t in gcc cc c++ g++ clang make npm node; do command -v $t; done; true").split()
    assert tools[0] != "0", "the image runs as root"
    assert tools[1:] == [], "the runtime image holds build tools: %s" % tools[1:]


def run():
    t = time.time()
    subprocess.run([os.path.join(ROOT, "scripts", "image.sh"), "--prebuilt", BIN, "--tag", IMAGE], check=True)
    log("image built the fast way in %.0f s" % (time.time() - t))
    check_image()

    base, (store, fleet) = store_dirs()
    # Version 1, built before the stack as its build job would (same image, user and flags), so the stack
    # starts with the store present.
    docker("run", "--rm", "--entrypoint", "sh", "-v", store + ":/data", IMAGE, "-c",
           "exec roadmap-build --out /data --if-missing " + V1_FLAGS)
    v1 = listed(store)[0]["id"]
    port = free_port()
    env = {"IMAGE": IMAGE, "STORE": store, "FLEET_STORE": fleet, "REPLICAS": "2", "REPLICA_CPUS": "1",
           "EDGE_PORT": str(port), "BUILD_FLAGS": V1_FLAGS, "FLEET_SIZE": "3"}
    t = time.time()
    stack = Stack(NAME, os.path.join(ROOT, "docker", "stack.yaml"), env)
    load = None
    try:
        wait_for("two healthy replicas", lambda: healthy_replicas(stack, 2), 120)
        wait_for("the edge", lambda: edge_ready(port), 60)
        ready_s = time.time() - t
        log("stack from nothing to ready (store present): %.1f s" % ready_s)

        for cid in stack.running_containers("server"):
            mounts = json.loads(docker("inspect", "--format", "{{json .Mounts}}", cid))
            data = [m for m in mounts if m["Destination"] == "/data"]
            assert data and not data[0]["RW"], "the store is not mounted read-only in a replica: %s" % mounts
        status, _, body = request(port, "GET", "/v1/roadmap")
        assert status == 200 and json.loads(body)["id"] == v1, (status, body[:200])
        n_configs = json.loads(body)["configurations"]

        load = Load(port, n_configs)
        load.wait_answers(200)
        victim = stack.running_containers("server")[0]
        log("killing replica container %s" % victim[:12])
        docker("kill", victim)
        wait_for("a replacement replica", lambda: victim not in (healthy_replicas(stack, 2) or [victim]), 120)
        log("replaced; %d answers so far" % len(load.latencies))
        load.wait_answers(100)

        # Version 2: the stack's build job again with other flags, then the rolling restart of the servers.
        docker("service", "update", "--detach", "--env-add", "BUILD_FLAGS=" + V2_FLAGS, stack.service("build"))
        wait_for("the build job", lambda: len(listed(store)) == 2 and stack.job_done("build")[0] >= 1, 180)
        v2 = [r["id"] for r in listed(store) if r["id"] != v1][0]
        log("roadmap %s built; rolling out" % v2)
        t = time.time()
        docker("service", "update", "--force", "--quiet", stack.service("server"), timeout=600)
        wait_for("two healthy replicas", lambda: healthy_replicas(stack, 2), 120)
        log("rollout took %.1f s" % (time.time() - t))
        load.wait_answers(100)
        load.stop()

        served = {container_health(c).get("roadmap") for c in stack.running_containers("server")}
        edge_ids = {json.loads(request(port, "GET", "/v1/health")[2])["roadmap"] for _ in range(20)}
        wait_for("the fleet job", lambda: stack.job_done("fleet")[0] >= 3, 120)
        fleet_prints = {r["fingerprint"] for r in listed(fleet)}
    finally:
        if load and load.running:
            load.stop()
        stack.close()
        subprocess.run(["rm", "-rf", base])

    bad = {k: v for k, v in load.statuses.items() if k != 200}
    log("%d answers in %.1f s with %d clients: %.1f plans/s, p99 %.0f ms; statuses %s; %d connection failures"
        % (len(load.latencies), load.seconds, CLIENTS, load.statuses.get(200, 0) / load.seconds, load.p99_ms(),
           load.statuses, len(load.errors)))
    assert not bad and not load.errors, "failed requests: statuses %s, errors %s" % (bad, load.errors[:5])
    assert load.statuses.get(200, 0) > 100, "too few answers to mean anything: %s" % load.statuses
    assert served == {v2}, "replicas serve %s, not the new roadmap %s" % (served, v2)
    assert edge_ids == {v2}, "the edge answered roadmaps %s, not only %s" % (edge_ids, v2)
    assert len(fleet_prints) == 3, "the fleet job built %d distinct roadmaps, not one per description" % len(fleet_prints)


def main():
    try:
        engine = Engine(SCRATCH)
    except Unavailable as e:
        print("SKIPPED: %s" % e, flush=True)
        return 77
    try:
        run()
    finally:
        engine.close()
    log("passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
