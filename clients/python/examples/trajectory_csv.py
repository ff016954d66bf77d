"""Plans a query with a timed trajectory (docs/spec.md 10.4) and writes it as CSV, one row every dt:
t, then the 3 n actuator lengths of an arm of n sections (s1.l1 ... sN.l3, the trajectory's joint_names),
ready for set-point streaming.

    python3 trajectory_csv.py --url http://127.0.0.1:8080 [--vmax 0.02] [--amax 0.05] [--dt 0.02] > motion.csv"""
import argparse
import csv
import sys

from roadmap_client import ConfigId, Options, PlanRequest, Point, RoadmapClient, TrajectoryOptions


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", default="http://127.0.0.1:8080")
    ap.add_argument("--vmax", type=float, default=0.02)
    ap.add_argument("--amax", type=float, default=0.05)
    ap.add_argument("--dt", type=float, default=0.02)
    args = ap.parse_args()
    client = RoadmapClient(args.url, timeout=60)
    n = client.roadmap().configurations
    goal = client.fk(ConfigId(3 * n // 4)).tip
    limits = TrajectoryOptions(max_velocity=args.vmax, max_acceleration=args.amax, dt=args.dt)
    answer = client.plan(PlanRequest(ConfigId(n // 4), Point(*goal), options=Options(trajectory=limits)))
    if not answer.ok or answer.trajectory is None:
        print("no trajectory: status %s %s" % (answer.status, answer.reason or ""), file=sys.stderr)
        return 1
    traj = answer.trajectory
    out = csv.writer(sys.stdout)
    out.writerow(["t"] + traj.joint_names)
    for p in traj.points:
        out.writerow(["%.4f" % p.t] + ["%.6f" % x for x in p.lengths])
    print("%d samples, %.2f s, %d waypoints" % (len(traj.points), traj.duration, len(answer.waypoints)),
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
