// The API side of trajectories (SPEC 10.4): options.trajectory in, the answer's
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

// Plans, validates and samples the motion through `waypoints` and renders it. Throws
// RequestError too_many_points (naming options.trajectory.dt) when the samples would be more
// than max_points.
// RequestError deadline_exceeded when the deadline passes before the motion is certified.
nlohmann::json trajectoryJson(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                              const ValidityChecker& validity, Deadline deadline, size_t max_points);

}  // namespace roadmap
