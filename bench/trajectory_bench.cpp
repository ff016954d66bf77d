// roadmap-trajectory-bench: timed trajectories (docs/spec.md 10.4) over the benchmark cases of
// docs/spec.md 9: duration against the lower bound and against stopping at every corner, and the
// time to compute them.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <nlohmann/json.hpp>

#include "cases.h"
#include "roadmap/trajectory/trajectory.h"
#include "roadmap/util/command_line.h"

using namespace roadmap;
using namespace roadmap::bench;
using nlohmann::json;

namespace {

const char* kUsage =
    "usage: roadmap-trajectory-bench --data DIR [--cases N] [--seed S] [--velocity V] [--acceleration A]\n"
    "                                [--dt S] [--tolerance E] [--arm-radius R] [--json FILE]\n"
    "  plans the cases of roadmap-bench, times each answer with the same limits on every actuator\n"
    "  (defaults 0.01 m/s, 0.05 m/s^2, dt 0.01 s, tolerance 0.0005 m) and reports durations and timings\n";

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

json summary(const std::vector<double>& v) {
  return {{"median", quantile(v, 0.5)}, {"p95", quantile(v, 0.95)}, {"max", quantile(v, 1.0)}};
}

json runSet(const Planner& planner, bool obstacles, size_t count, uint64_t seed, const TrajectoryLimits& limits,
            double arm_radius) {
  std::vector<double> ratio, stop_ratio, ms, duration, waypoints;
  size_t reduced = 0, not_clear = 0;
  for (const BenchCase& c : drawCases(planner, count, obstacles, seed)) {
    PlanQuery q;
    q.start_id = c.start_id;
    q.goal_point = c.goal;
    q.obstacles = obstaclesOf(c);
    q.options.arm_radius = arm_radius;
    q.options.timeout_ms = 60000;
    PlanResult r = planner.plan(q);
    if (r.status != PlanStatus::Ok) continue;
    std::vector<ArmLengths> w;
    for (const Waypoint& p : r.path.waypoints) w.push_back(p.lengths);
    auto t0 = std::chrono::steady_clock::now();
    const Roadmap& rm = planner.roadmap();
    const ValidityChecker validity(rm.robot(), rm.record().disc, q.obstacles, arm_radius);
    const ObstacleList none;
    const ValidityChecker free_space(rm.robot(), rm.record().disc, none, arm_radius);
    PlannedMotion m = planMotion(w, limits, validity);
    std::vector<TrajectorySample> pts = sampleMotion(m.motion, limits.dt, m.end);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    TrajectoryLimits stop = limits;
    stop.path_tolerance = 0;
    double stop_s = planMotion(w, stop, free_space).motion.duration();
    duration.push_back(m.motion.duration());
    ratio.push_back(m.motion.duration() / m.lower_bound);
    stop_ratio.push_back(stop_s / m.motion.duration());
    waypoints.push_back(static_cast<double>(w.size()));
    reduced += m.corners_reduced > 0;
    not_clear += !m.clearance.clear;
  }
  return {{"answers", ratio.size()},
          {"waypoints", summary(waypoints)},
          {"duration_s", summary(duration)},
          {"duration_over_lower_bound", summary(ratio)},
          {"stop_at_corners_over_blended", summary(stop_ratio)},
          {"compute_ms", summary(ms)},
          {"answers_with_reduced_blends", reduced},
          {"answers_not_clear", not_clear}};
}

}  // namespace

int main(int argc, char** argv) {
  return runTool("roadmap-trajectory-bench", kUsage, argc, argv, [&]() -> int {
    CommandLine cl(argc, argv,
                   {"data", "cases", "seed", "velocity", "acceleration", "dt", "tolerance", "arm-radius", "json"}, {});
    if (!cl.has("data")) throw UsageError("--data DIR is required");
    TrajectoryLimits limits;
    limits.max_velocity = {cl.number("velocity", 0.01, 1e-6, 10)};
    limits.max_acceleration = {cl.number("acceleration", 0.05, 1e-6, 1000)};
    limits.dt = cl.number("dt", 0.01, 1e-4, 10);
    limits.path_tolerance = cl.number("tolerance", 0.0005, 0, 0.01);
    const double arm_radius = cl.number("arm-radius", 0.0, 0, 1);
    const size_t cases = static_cast<size_t>(cl.integer("cases", 100, 1, 1000000));
    const uint64_t seed = static_cast<uint64_t>(cl.integer("seed", 1, 0, 1ll << 62));
    auto rm = Roadmap::openNewest(cl.str("data", ""), OpenOptions{});
    ThreadPool pool(0);
    Planner planner(rm, &pool);
    json report = {{"roadmap", rm->id()},
                   {"cases", cases},
                   {"seed", seed},
                   {"limits",
                    {{"max_velocity", limits.max_velocity[0]},
                     {"max_acceleration", limits.max_acceleration[0]},
                     {"dt", limits.dt},
                     {"path_tolerance", limits.path_tolerance}}}};
    for (bool obstacles : {false, true})
      report[obstacles ? "obstacles" : "no_obstacles"] = runSet(planner, obstacles, cases, seed, limits, arm_radius);
    std::cout << report.dump(2) << "\n";
    if (cl.has("json")) std::ofstream(cl.str("json", "")) << report.dump(2) << "\n";
    return 0;
  });
}
