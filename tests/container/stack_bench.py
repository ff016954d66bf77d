#!/usr/bin/env python3
"""Throughput of the Swarm stack (two replicas of one core each, and one of two, through the edge) beside one
server on the same cores (scripts/serve.sh on the host), same store, the same 32 closed-loop clients sending the same plans (two spheres each, default mode). A benchmark, not a test.
  ROADMAP_BIN=build ROADMAP_SCRATCH=/tmp/bench python3 tests/container/stack_bench.py --store COPY_OF_STORE
The store must be writable by uid 10001 (the stack's build job takes its lock): use a copy of a read-only one.
Needs the image (scripts/image.sh --prebuilt build --tag continuum-roadmap:container-test) and a swarm.
"""
import argparse
import json
import os
import random
import subprocess
import time

import test_stack as t
from engine import Stack, docker


def plans(port, n_configs):
    """Plans between drawn configurations with two spheres on drawn tips (as scripts/load_bench.py), default mode."""
    rng = random.Random(1)
    bodies = []
    for _ in range(200):
        spheres = []
        for _ in range(2):
            tip = json.loads(t.request(port, "POST", "/v1/fk", {"config": {"id": rng.randrange(n_configs)}})[2])["tip"]
            spheres.append({"type": "sphere", "center": tip, "radius": round(rng.uniform(0.03, 0.1), 4)})
        bodies.append({"start": {"id": rng.randrange(n_configs)}, "goal": {"id": rng.randrange(n_configs)},
                       "obstacles": spheres})
    return lambda client_rng: bodies[client_rng.randrange(len(bodies))]


def memory_charged(containers):
    """Memory charged to each container (docker stats: resident memory and the page cache of the store it read)."""
    out = []
    for cid in containers:
        line = docker("stats", "--no-stream", "--format", "{{.MemUsage}}", cid)
        out.append(line.split("/")[0].strip())
    return out


def measure(port, n_configs, seconds, make_body, containers=()):
    t.wait_for("the deployment", lambda: t.edge_ready(port), 300)
    load = t.Load(port, n_configs, make_body)
    time.sleep(seconds)
    memory = memory_charged(containers)
    load.stop()
    return {"memory_per_replica": memory, "answers": len(load.latencies), "seconds": round(load.seconds, 1),
            "plans_per_s": round(load.statuses.get(200, 0) / load.seconds, 2), "p99_ms": round(load.p99_ms()),
            "statuses": {str(k): v for k, v in load.statuses.items()}, "connection_failures": len(load.errors)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--store", required=True)
    ap.add_argument("--seconds", type=int, default=30)
    args = ap.parse_args()
    results = {}

    port = t.free_port()
    env = dict(os.environ, BUILD=t.BIN, DATA=args.store, HOST="127.0.0.1", PORT=str(port), THREADS="2",
               MAX_IN_FLIGHT="2")
    serve = subprocess.Popen([os.path.join(t.ROOT, "scripts", "serve.sh")], env=env, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    try:
        t.wait_for("serve.sh", lambda: t.edge_ready(port), 300)
        n = json.loads(t.request(port, "GET", "/v1/roadmap")[2])["configurations"]
        make_body = plans(port, n)
        results["one server, 2 threads (serve.sh)"] = measure(port, n, args.seconds, make_body)
    finally:
        serve.terminate()
        serve.wait()

    for replicas, cpus in ((1, 2), (2, 1)):
        port = t.free_port()
        stack = Stack("roadmapbench", os.path.join(t.ROOT, "docker", "stack.yaml"),
                      {"IMAGE": t.IMAGE, "STORE": args.store, "FLEET_STORE": args.store, "REPLICAS": str(replicas),
                       "REPLICA_CPUS": str(cpus), "EDGE_PORT": str(port), "FLEET_SIZE": "0"})
        try:
            t.wait_for("healthy replicas", lambda: t.healthy_replicas(stack, replicas), 300)
            key = "stack, %d replica(s) x %d thread(s), through the edge" % (replicas, cpus)
            results[key] = measure(port, n, args.seconds, make_body, stack.running_containers("server"))
        finally:
            stack.close()
    print(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
