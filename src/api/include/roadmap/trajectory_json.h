// The API side of trajectories (docs/spec.md 10.4): options.trajectory in, the answer's
// "trajectory" field out, shaped after ROS trajectory_msgs/JointTrajectory.
#pragma once

#include <nlohmann/json.hpp>

#include "roadmap/trajectory.h"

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

// Plans, validates and samples the motion through `waypoints` (all the computing; an endpoint's run
// step calls it). polyline: the certified verdict on the waypoints' own motion, when the caller has
// one (planMotion then stops at every corner if the deadline passes). Throws RequestError
// too_many_points (naming options.trajectory.dt) when the samples would be more than max_points, and
// deadline_exceeded when the deadline passes before any motion is certified.
ComputedTrajectory computeTrajectory(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                                     const ValidityChecker& validity, Deadline deadline, size_t max_points,
                                     const MotionClearance* polyline = nullptr);

// The answer's "trajectory" field; formats only.
nlohmann::json renderTrajectory(const ComputedTrajectory& trajectory);

// computeTrajectory, then renderTrajectory.
nlohmann::json trajectoryJson(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                              const ValidityChecker& validity, Deadline deadline, size_t max_points);

}  // namespace roadmap
