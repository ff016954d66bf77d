// The API side of trajectories (docs/spec.md 10.4): options.trajectory in, the answer's
// "trajectory" field out, shaped after ROS trajectory_msgs/JointTrajectory.
#pragma once

#include <atomic>
#include <cstddef>

#include <nlohmann/json.hpp>

#include "roadmap/trajectory/trajectory.h"

namespace roadmap {

// Parses options.trajectory. Throws RequestError naming the field (invalid_field,
// missing_field, unknown_field).
TrajectoryLimits parseTrajectoryOptions(const nlohmann::json& j);

// The nine actuator names: s1.l1, s1.l2, s1.l3, ..., s3.l3.
nlohmann::json trajectoryJointNames();

// A trajectory computed for an answer: the planned motion, its samples, and how long both took.
struct ComputedTrajectory {
  PlannedMotion planned;
  std::vector<TrajectorySample> samples;
  TrajectoryLimits limits;
  double compute_ms = 0;
};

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

// Plans, validates and samples the motion through `waypoints` (all the computing; an endpoint's run
// step calls it). polyline: the certified verdict on the waypoints' own motion, when the caller has
// one (planMotion then stops at every corner if the deadline passes). Throws RequestError
// too_many_points (naming options.trajectory.dt) when the samples would be more than max_points (checked
// first against the duration's lower bound, before any collision check), or more than the points left in
// `budget` (a batch's, when given), and deadline_exceeded when the deadline passes before any motion is
// certified.
ComputedTrajectory computeTrajectory(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                                     const ValidityChecker& validity, Deadline deadline, size_t max_points,
                                     const MotionClearance* polyline = nullptr,
                                     TrajectoryPointBudget* budget = nullptr);

// The answer's "trajectory" field; formats only.
nlohmann::json renderTrajectory(const ComputedTrajectory& trajectory);

// computeTrajectory, then renderTrajectory.
nlohmann::json trajectoryJson(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                              const ValidityChecker& validity, Deadline deadline, size_t max_points);

}  // namespace roadmap
