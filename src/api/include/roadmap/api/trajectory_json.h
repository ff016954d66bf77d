// The API side of trajectories (docs/spec.md 10.4): options.trajectory in, the answer's
// "trajectory" field out, shaped after ROS trajectory_msgs/JointTrajectory.
#pragma once

#include <cstddef>

#include <nlohmann/json.hpp>

#include "roadmap/pipeline/answer_trajectory.h"

namespace roadmap {

// Parses options.trajectory. Throws RequestError naming the field (invalid_field,
// missing_field, unknown_field).
TrajectoryLimits parseTrajectoryOptions(const nlohmann::json& j);

// The nine actuator names: s1.l1, s1.l2, s1.l3, ..., s3.l3.
nlohmann::json trajectoryJointNames();

// A refused trajectory as the request's error: too_many_points (naming options.trajectory.dt, or the
// batch's --max-batch-points) or deadline_exceeded. Always throws RequestError.
[[noreturn]] void throwRefusal(const TrajectoryRefusal& refusal);

// The answer's "trajectory" field of a trajectory step's outcome (throwRefusal for a refusal); null
// without either.
nlohmann::json renderTrajectory(const TrajectoryOutcome& outcome);
nlohmann::json renderTrajectory(const ComputedTrajectory& trajectory);

// computeTrajectory (the checker's deadline), then renderTrajectory.
nlohmann::json trajectoryJson(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                              const ValidityChecker& validity, size_t max_points);

}  // namespace roadmap
