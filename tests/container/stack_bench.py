#!/usr/bin/env python3
"""Throughput of the Swarm stack (two replicas of one core each, through the edge) beside one server on the same
cores (scripts/serve.sh on the host), same store, same closed-loop plan clients. A benchmark, not a test.
  ROADMAP_BIN=build ROADMAP_SCRATCH=/tmp/bench python3 tests/container/stack_bench.py --store COPY_OF_STORE
The store must be writable by uid 10001 (the stack's build job takes its lock): use a copy of a read-only one.
Needs the image (scripts/image.sh --prebuilt build --tag continuum-roadmap:container-test) and a swarm.
"""
import argparse
import json
import os
import subprocess
import time

import test_stack as t
from engine import Stack


def measure(port, n_configs, seconds, options):
    t.wait_for("the deployment", lambda: t.edge_ready(port), 300)
    load = t.Load(port, n_configs, options)
    time.sleep(seconds)
    load.stop()
    return {"answers": len(load.latencies), "seconds": round(load.seconds, 1),
            "plans_per_s": round(load.statuses.get(200, 0) / load.seconds, 2), "p99_ms": round(load.p99_ms()),
            "statuses": {str(k): v for k, v in load.statuses.items()}, "connection_failures": len(load.errors)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--store", required=True)
    ap.add_argument("--seconds", type=int, default=30)
    ap.add_argument("--refine", default="none")
    args = ap.parse_args()
    options = {"refine": args.refine}
    results = {}

    port = t.free_port()
    env = dict(os.environ, BUILD=t.BIN, DATA=args.store, HOST="127.0.0.1", PORT=str(port), THREADS="2",
               MAX_IN_FLIGHT="2")
    serve = subprocess.Popen([os.path.join(t.ROOT, "scripts", "serve.sh")], env=env, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    try:
        t.wait_for("serve.sh", lambda: t.edge_ready(port), 300)
        n = json.loads(t.request(port, "GET", "/v1/roadmap")[1])["configurations"]
        results["one server, 2 threads (serve.sh)"] = measure(port, n, args.seconds, options)
    finally:
        serve.terminate()
        serve.wait()

    port = t.free_port()
    stack = Stack("roadmapbench", os.path.join(t.ROOT, "docker", "stack.yaml"),
                  {"IMAGE": t.IMAGE, "STORE": args.store, "FLEET_STORE": args.store, "REPLICAS": "2",
                   "REPLICA_CPUS": "1", "EDGE_PORT": str(port), "FLEET_SIZE": "0"})
    try:
        t.wait_for("two healthy replicas", lambda: t.healthy_replicas(stack, 2), 300)
        results["stack, 2 replicas x 1 thread, through the edge"] = measure(port, n, args.seconds, options)
    finally:
        stack.close()
    print(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
