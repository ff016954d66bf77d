#!/usr/bin/env python3
"""Load benchmark of the default deployment (a benchmark, not a test; docs/deployment.md).

Starts scripts/serve.sh on DATA (the full roadmap by default) on a free loopback port, then runs closed-loop
plan clients (1, 8, 32, 128 by default, DURATION s each) and last the same full load together with 64 slow
senders while a prober checks /v1/health ten times a second. Prints a markdown table and writes JSON.

  python3 scripts/load_bench.py --data data --duration 60 --json load.json

Every request goes to 127.0.0.1 only, and every loop stops by itself at its deadline.
"""
import argparse
import json
import os
import random
import re
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "integration"))
from http_wire import request  # noqa: E402 (raw HTTP on loopback, shared with the tests)


def rss_mb(pids):
    total = 0
    for pid in pids:
        try:
            with open("/proc/%d/status" % pid) as f:
                total += int(re.search(r"VmRSS:\s+(\d+)", f.read()).group(1))
        except OSError:
            pass
    return total / 1024.0


def deployment_pids(log_text):
    m = re.search(r"\(pids (\d+), (\d+)\)", log_text)
    nginx, server = int(m.group(1)), int(m.group(2))
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(nginx)], capture_output=True, text=True).stdout
    return [server, nginx] + [int(p) for p in out.split()]


def percentile(values, q):
    if not values:
        return None
    v = sorted(values)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


def make_requests(port, n_configs, count, seed):
    """Plans between uniformly drawn configurations; every other one with two spheres on drawn tips."""
    rng = random.Random(seed)
    out = []
    for i in range(count):
        req = {"start": {"id": rng.randrange(n_configs)}, "goal": {"id": rng.randrange(n_configs)}}
        if i % 2:
            spheres = []
            for _ in range(2):
                fk = {"config": {"id": rng.randrange(n_configs)}}
                status, _, body = request(port, "POST", "/v1/fk", fk, timeout=180)
                spheres.append({"type": "sphere", "center": json.loads(body)["tip"],
                                "radius": round(rng.uniform(0.03, 0.1), 4)})
            req["obstacles"] = spheres
        out.append(req)
    return out


def closed_loop(port, clients, duration, requests):
    """`clients` threads, each sending the next plan as soon as the last is answered, for `duration` s."""
    lock, latencies, statuses, errors = threading.Lock(), [], {}, []
    end = time.monotonic() + duration

    def client(k):
        i = k * 7919
        while time.monotonic() < end:
            req = requests[i % len(requests)]
            i += 1
            t0 = time.monotonic()
            try:
                status = request(port, "POST", "/v1/plan", req, timeout=180)[0]
            except OSError as e:
                with lock:
                    errors.append(str(e))
                continue
            dt = time.monotonic() - t0
            with lock:
                latencies.append(dt)
                statuses[status] = statuses.get(status, 0) + 1

    threads = [threading.Thread(target=client, args=(k,)) for k in range(clients)]
    t0 = time.monotonic()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    wall = time.monotonic() - t0
    return {"clients": clients, "seconds": wall, "answers": len(latencies),
            "throughput_per_s": statuses.get(200, 0) / wall, "statuses": {str(k): v for k, v in statuses.items()},
            "socket_errors": len(errors), "p50_ms": 1000 * percentile(latencies, 0.5),
            "p95_ms": 1000 * percentile(latencies, 0.95), "max_ms": 1000 * max(latencies)}


def slow_senders(port, count, end):
    """`count` connections that send a header byte every 0.5 s until `end` (or until the proxy drops them)."""
    socks, reopened = [], [0]
    def opened():
        s = socket.create_connection(("127.0.0.1", port), timeout=5)
        s.sendall(b"POST /v1/plan HTTP/1.1\r\nHost: x\r\n")
        return s
    socks = [opened() for _ in range(count)]
    while time.monotonic() < end:
        for k, s in enumerate(socks):
            try:
                s.send(b"X")
            except OSError:
                s.close()
                socks[k] = opened()  # dropped by the header timeout: come back, as an attacker would
                reopened[0] += 1
        time.sleep(0.5)
    for s in socks:
        s.close()
    return reopened[0]


def health_probe(port, end, out):
    while time.monotonic() < end:
        t0 = time.monotonic()
        try:
            status = request(port, "GET", "/v1/health", timeout=30)[0]
        except OSError:
            status = "error"
        out.append((status, time.monotonic() - t0))
        time.sleep(0.1)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default="data")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--duration", type=float, default=60)
    ap.add_argument("--clients", default="1,8,32,128")
    ap.add_argument("--slow", type=int, default=64, help="slow senders in the last phase")
    ap.add_argument("--mixed-clients", type=int, default=32, help="plan clients beside the slow senders")
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--seed", type=int, default=11)
    args = ap.parse_args()

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    log = tempfile.NamedTemporaryFile("w+", prefix="load-bench-", suffix=".log", delete=False)
    env = dict(os.environ, BUILD=args.build, DATA=args.data, HOST="127.0.0.1", PORT=str(port))
    proc = subprocess.Popen([os.path.join(ROOT, "scripts", "serve.sh")], env=env, stdout=log, stderr=log)
    try:
        deadline = time.time() + 300
        while True:
            try:
                if request(port, "GET", "/v1/health", timeout=5)[0] == 200:
                    break
            except (OSError, IndexError):
                pass
            if proc.poll() is not None or time.time() > deadline:
                sys.exit("serve.sh did not come up: " + open(log.name).read())
            time.sleep(0.2)
        pids = deployment_pids(open(log.name).read())
        info = json.loads(request(port, "GET", "/v1/roadmap", timeout=180)[2])
        requests = make_requests(port, info["configurations"], 200, args.seed)
        report = {"roadmap": info["id"], "configurations": info["configurations"], "cores": os.cpu_count(),
                  "duration_s": args.duration, "phases": []}
        # Single-query time: one client, sequential, the same requests.
        for clients in [int(c) for c in args.clients.split(",")]:
            before = rss_mb(pids)
            phase = closed_loop(port, clients, args.duration, requests)
            phase.update(rss_before_mb=before, rss_after_mb=rss_mb(pids))
            report["phases"].append(phase)
            print("clients %(clients)4d: %(throughput_per_s).2f plans/s, p50 %(p50_ms).0f ms, p95 %(p95_ms).0f ms, "
                  "max %(max_ms).0f ms, statuses %(statuses)s, RSS %(rss_before_mb).0f -> %(rss_after_mb).0f MB"
                  % phase, flush=True)
        # Full load with slow senders beside it, health probed ten times a second.
        end = time.monotonic() + args.duration
        probes, reopened = [], [0]
        prober = threading.Thread(target=health_probe, args=(port, end, probes))
        attacker = threading.Thread(target=lambda: reopened.__setitem__(0, slow_senders(port, args.slow, end)))
        before = rss_mb(pids)
        attacker.start()
        prober.start()
        phase = closed_loop(port, args.mixed_clients, args.duration, requests)
        attacker.join()
        prober.join()
        times = [t for s, t in probes if s == 200]
        phase.update(rss_before_mb=before, rss_after_mb=rss_mb(pids), slow_senders=args.slow,
                     slow_reconnects=reopened[0], health_probes=len(probes),
                     health_non_200=sum(1 for s, _ in probes if s != 200),
                     health_p50_ms=1000 * percentile(times, 0.5), health_p99_ms=1000 * percentile(times, 0.99),
                     health_max_ms=1000 * max(times))
        report["mixed"] = phase
        print("slow %d + %d clients: %.2f plans/s, statuses %s; health p50 %.1f ms, p99 %.1f ms, max %.1f ms "
              "(%d probes, %d non-200)" % (args.slow, args.mixed_clients, phase["throughput_per_s"],
                                           phase["statuses"], phase["health_p50_ms"], phase["health_p99_ms"],
                                           phase["health_max_ms"], len(probes), phase["health_non_200"]), flush=True)
        single = report["phases"][0]
        if single["clients"] == 1:
            report["single_query_s"] = single["seconds"] / max(1, single["answers"])
            report["target_throughput_per_s"] = 0.95 * os.cpu_count() / report["single_query_s"]
        print("\n| clients | plans/s | p50 ms | p95 ms | max ms | statuses | RSS before -> after MB |")
        print("|---:|---:|---:|---:|---:|---|---|")
        for p in report["phases"] + [phase]:
            label = str(p["clients"]) + (" + %d slow" % p["slow_senders"] if "slow_senders" in p else "")
            print("| %s | %.2f | %.0f | %.0f | %.0f | %s | %.0f -> %.0f |" % (
                label, p["throughput_per_s"], p["p50_ms"], p["p95_ms"], p["max_ms"],
                ", ".join("%s: %d" % kv for kv in sorted(p["statuses"].items())), p["rss_before_mb"],
                p["rss_after_mb"]))
        if args.json:
            with open(args.json, "w") as f:
                json.dump(report, f, indent=2)
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(180)
        except subprocess.TimeoutExpired:
            proc.kill()
        os.unlink(log.name)


if __name__ == "__main__":
    main()
