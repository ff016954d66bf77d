// A sensor's pose in the arm's base frame: p_base = orientation * p_sensor + position.
#pragma once

#include <Eigen/Geometry>
#include <vector>

namespace roadmap::sensors {

struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double orientation[4] = {1, 0, 0, 0};  // [w, x, y, z], unit within 1e-6 (checkPose)
};

// Throws SensorError naming "pose.position" or "pose.orientation" for a non-finite position, or an
// orientation that is not finite or whose norm is off 1 by more than 1e-6 (it is normalised within).
Eigen::Isometry3d checkPose(const Pose& pose);

}  // namespace roadmap::sensors
