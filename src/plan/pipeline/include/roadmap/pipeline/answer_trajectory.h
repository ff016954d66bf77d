// The trajectory step of an answer (docs/spec.md 10.4): the timed motion through an answered path, or why
// it is refused (too many points, a batch's point budget spent, the deadline). Thread-safe.
#pragma once

#include <atomic>
#include <cstddef>
#include <optional>
#include <vector>

#include "roadmap/trajectory/trajectory.h"

namespace roadmap {

// The trajectory points that the answers of one batch may hold together (docs/spec.md 10.5), taken by
// each answer's trajectory as it is computed. Thread-safe.
class TrajectoryPointBudget {
 public:
  explicit TrajectoryPointBudget(size_t limit) : limit_(limit) {}
  // Takes n points; false (taking none) when fewer than n are left.
  bool take(size_t n) {
    size_t used = used_.load();
    do {
      if (n > limit_ - used) return false;
    } while (!used_.compare_exchange_weak(used, used + n));
    return true;
  }
  size_t left() const { return limit_ - used_.load(); }
  size_t limit() const { return limit_; }

 private:
  const size_t limit_;
  std::atomic<size_t> used_{0};
};

// A trajectory computed for an answer: the planned motion, its samples, and how long both took.
struct ComputedTrajectory {
  PlannedMotion planned;
  std::vector<TrajectorySample> samples;
  TrajectoryLimits limits;
  double compute_ms = 0;
};

// Why no trajectory: more samples than the answer's limit (counted first from the duration's lower bound,
// before any collision check: at_least), more than the batch's budget has left, the deadline passed
// before any motion was certified, or a limit gives neither one value nor one per actuator of the arm.
struct TrajectoryRefusal {
  enum class Kind { TooManyPoints, OverBudget, DeadlineExceeded, LimitsMismatch } kind = Kind::TooManyPoints;
  TrajectoryLimits limits;
  int actuators = 0;  // the arm's: 3 per section
  size_t points = 0;  // the samples the trajectory would have (at least, with at_least)
  bool at_least = false;
  double duration = 0;                       // s: the motion's, or its lower bound with at_least
  size_t max_points = 0;                     // TooManyPoints: the answer's limit
  size_t budget_left = 0, budget_limit = 0;  // OverBudget: the batch's points when refused
};

struct TrajectoryOutcome {
  std::optional<ComputedTrajectory> trajectory;
  std::optional<TrajectoryRefusal> refusal;
};

// Plans, validates and samples the motion through `waypoints`. polyline: the certified verdict on the
// waypoints' own motion, when the caller has one (planMotion then stops at every corner if the deadline
// passes). budget: a batch's, when given; the points are taken from it only when the trajectory is answered.
TrajectoryOutcome computeTrajectory(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                                    const ValidityChecker& validity, size_t max_points,
                                    const MotionClearance* polyline = nullptr, TrajectoryPointBudget* budget = nullptr);

}  // namespace roadmap
