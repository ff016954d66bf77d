"""Not a test: the measurement of docs/deployment.md "A fleet in one server". For each robot of a running
roadmap-server, in order: its first request (which maps it), N plans from a fixed seed, then the server's
resident memory (Rss, and Anonymous of /proc/PID/smaps_rollup: Rss minus the file-backed pages) and the plans'
median and p90 latency seen by this client.
usage: fleet_memory.py PORT PID ROBOT[,ROBOT...] [--queries N] [--exact] [--unprefixed]"""
import json
import random
import statistics
import sys
import time
import urllib.request


def main():
    port, pid, names = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3].split(",")
    n_queries = int(sys.argv[sys.argv.index("--queries") + 1]) if "--queries" in sys.argv else 20
    options = {"refine": "none"} if "--exact" in sys.argv else {}

    def call(method, path, body=None):
        req = urllib.request.Request("http://127.0.0.1:%d%s" % (port, path), method=method,
                                     data=None if body is None else json.dumps(body).encode(),
                                     headers={"Content-Type": "application/json"})
        with urllib.request.urlopen(req, timeout=120) as r:
            return json.loads(r.read())

    def memory_mb():
        fields = {}
        with open("/proc/%d/smaps_rollup" % pid) as f:
            for line in f:
                parts = line.split()
                if len(parts) >= 3 and parts[-1] == "kB":
                    fields[parts[0].rstrip(":")] = int(parts[1])
        return fields["Rss"] / 1024, (fields["Anonymous"] + fields.get("Pss_Shmem", 0)) / 1024

    print("start: Rss %.1f MB, anonymous %.1f MB" % memory_mb())
    for name in names:
        prefix = "/v1" if "--unprefixed" in sys.argv else "/v1/robots/%s" % name
        t0 = time.monotonic()
        n = call("GET", prefix + "/roadmap")["configurations"]
        call("POST", prefix + "/fk", {"config": {"id": 0}})
        mapped_s = time.monotonic() - t0
        rng, times = random.Random(7), []
        for _ in range(n_queries):
            goal = call("POST", prefix + "/fk", {"config": {"id": rng.randrange(n)}})["tip"]
            body = {"start": {"id": rng.randrange(n)}, "goal": {"point": goal}, "options": options}
            t = time.monotonic()
            answer = call("POST", prefix + "/plan", body)
            times.append((time.monotonic() - t) * 1000)
            if answer["status"] != "ok":
                sys.exit("%s: %s" % (name, json.dumps(answer)[:300]))
        times.sort()
        print("%s: first request %.1f s; plan median %.1f ms, p90 %.1f ms over %d; then Rss %.1f MB, anonymous %.1f MB"
              % ((name, mapped_s, statistics.median(times), times[int(0.9 * (len(times) - 1))], len(times))
                 + memory_mb()))


if __name__ == "__main__":
    main()
