"""Sends several plan queries in one POST /v1/plan/batch; a bad query gets its own error, the others
their answers.

    python3 batch_plans.py --url http://127.0.0.1:8080 [--count 4]"""
import argparse
import sys

from roadmap_client import ApiError, ConfigId, Options, PlanRequest, Point, RoadmapClient


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--count", type=int, default=4)
    args = ap.parse_args()
    client = RoadmapClient(args.url, timeout=120)
    n = client.roadmap().configurations
    queries = []
    for k in range(args.count):
        goal = client.fk(ConfigId((k + 1) * n // (args.count + 2))).tip
        queries.append(PlanRequest(ConfigId(k * n // (args.count + 1)), Point(*goal)))
    queries.append(PlanRequest(ConfigId(n), Point(0.0, 0.0, 0.3)))  # no such id: refused on its own
    results = client.plan_batch(queries, options=Options(metric="actuator"))
    for i, r in enumerate(results):
        if isinstance(r, ApiError):
            print("query %d: error %s: %s" % (i, r.code, r.message))
        else:
            print("query %d: %s cost %s, %d waypoints" % (i, r.status, r.cost, len(r.waypoints)))
    answered = sum(1 for r in results if not isinstance(r, ApiError))
    return 0 if answered == args.count else 1


if __name__ == "__main__":
    sys.exit(main())
