// The API side of trajectories (docs/spec.md 10.4): options.trajectory in, the answer's
// "trajectory" field out, shaped after ROS trajectory_msgs/JointTrajectory.
#pragma once

#include <cstddef>

#include <nlohmann/json.hpp>

#include "roadmap/pipeline/answer_trajectory.h"

namespace roadmap {

// Parses options.trajectory for an arm of `sections` sections: each limit one number, or an array of
// 3 per section. Throws RequestError naming the field (invalid_field, missing_field, unknown_field).
TrajectoryLimits parseTrajectoryOptions(const nlohmann::json& j, int sections);

// The 3 n actuator names of an arm of n sections: s1.l1, s1.l2, s1.l3, ..., sn.l3.
nlohmann::json trajectoryJointNames(int sections);

// A refused trajectory as the request's error: too_many_points (naming options.trajectory.dt, or the
// batch's --max-batch-points), deadline_exceeded, or invalid_field naming a limit with another arm's
// number of values. Always throws RequestError.
[[noreturn]] void throwRefusal(const TrajectoryRefusal& refusal);

// The answer's "trajectory" field of a trajectory step's outcome (throwRefusal for a refusal); null
// without either.
nlohmann::json renderTrajectory(const TrajectoryOutcome& outcome);
nlohmann::json renderTrajectory(const ComputedTrajectory& trajectory);

// computeTrajectory (the checker's deadline), then renderTrajectory.
nlohmann::json trajectoryJson(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                              const ValidityChecker& validity, size_t max_points);

}  // namespace roadmap
