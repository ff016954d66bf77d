"""Plans one query around a sphere and prints the roadmap answer beside the IK baseline's.

    python3 plan_once.py --url http://127.0.0.1:8080 [--start-id N] [--goal X Y Z]
Without --start-id/--goal it takes two configurations of the served roadmap (a third and two thirds
into its ids) and the goal at the second one's tip."""
import argparse
import sys

from roadmap_client import ApiError, ConfigId, Options, PlanRequest, Point, RoadmapClient, Sphere


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--start-id", type=int)
    ap.add_argument("--goal", type=float, nargs=3)
    args = ap.parse_args()
    client = RoadmapClient(args.url, timeout=60)
    info = client.roadmap()
    print("roadmap %s: %d configurations, cubes of %g m" % (info.id, info.configurations, info.cube_size))
    start = args.start_id if args.start_id is not None else info.configurations // 3
    goal = args.goal or client.fk(ConfigId(2 * info.configurations // 3)).tip
    start_tip = client.fk(ConfigId(start)).tip
    middle = [(a + b) / 2 for a, b in zip(start_tip, goal)]
    request = PlanRequest(ConfigId(start), Point(*goal), obstacles=[Sphere(middle, 0.03)],
                          options=Options(metric="angles"))
    try:
        plan = client.plan(request)
        ik = client.ik(request)
    except ApiError as e:
        print("refused: %s (HTTP %d): %s" % (e.code, e.http_status, e.message), file=sys.stderr)
        return 1
    for name, a in (("roadmap", plan), ("IK", ik)):
        cost = "%.4f" % a.cost if a.cost is not None else "-"
        print("%-8s status %-8s cost %-8s waypoints %3d  %.1f ms%s" % (
            name, a.status, cost, len(a.waypoints), a.time_ms or 0.0, " (%s)" % a.reason if a.reason else ""))
    return 0 if plan.ok else 2


if __name__ == "__main__":
    sys.exit(main())
