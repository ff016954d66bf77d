#include "roadmap/pipeline/answer_trajectory.h"

#include <chrono>

namespace roadmap {

TrajectoryOutcome computeTrajectory(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                                    const ValidityChecker& validity, size_t max_points, const MotionClearance* polyline,
                                    TrajectoryPointBudget* budget) {
  auto t0 = std::chrono::steady_clock::now();
  TrajectoryOutcome out;
  const int actuators = 3 * validity.robot().sectionCount();
  auto refuse = [&](TrajectoryRefusal::Kind kind, size_t points, double duration, bool at_least) {
    TrajectoryRefusal r;
    r.kind = kind;
    r.limits = limits;
    r.actuators = actuators;
    r.points = points;
    r.duration = duration;
    r.at_least = at_least;
    r.max_points = max_points;
    if (budget) {
      r.budget_left = budget->left();
      r.budget_limit = budget->limit();
    }
    out.refusal = r;
    return out;
  };
  if (!limits.fits(actuators)) return refuse(TrajectoryRefusal::Kind::LimitsMismatch, 0, 0, false);
  // No motion is shorter than the lower bound: a trajectory over the limits is refused before the blends'
  // collision check, which is most of the work (docs/spec.md 10.4).
  const double shortest = durationLowerBound(distinctWaypoints(waypoints), limits);
  const size_t at_least = sampleCount(shortest, limits.dt);
  if (at_least > max_points) return refuse(TrajectoryRefusal::Kind::TooManyPoints, at_least, shortest, true);
  if (budget && at_least > budget->left()) return refuse(TrajectoryRefusal::Kind::OverBudget, at_least, shortest, true);
  ComputedTrajectory t{planMotion(waypoints, limits, validity, validity.deadline(), polyline), {}, limits, 0};
  const PlannedMotion& m = t.planned;
  if (m.timed_out) return refuse(TrajectoryRefusal::Kind::DeadlineExceeded, 0, 0, false);
  const size_t count = sampleCount(m.motion.duration(), limits.dt);
  if (count > max_points) return refuse(TrajectoryRefusal::Kind::TooManyPoints, count, m.motion.duration(), false);
  if (budget && !budget->take(count))
    return refuse(TrajectoryRefusal::Kind::OverBudget, count, m.motion.duration(), false);
  t.samples = sampleMotion(m.motion, limits.dt, m.end);
  t.compute_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.trajectory = std::move(t);
  return out;
}

}  // namespace roadmap
