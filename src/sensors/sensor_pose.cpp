#include "roadmap/sensors/sensor_pose.h"

#include <cmath>

#include "roadmap/sensors/sensor_error.h"

namespace roadmap::sensors {

Eigen::Isometry3d checkPose(const Pose& pose) {
  using K = SensorError::Kind;
  if (!pose.position.allFinite())
    throw SensorError(K::Invalid, "pose.position", "pose.position must be 3 finite numbers");
  const double* q = pose.orientation;
  double n2 = 0;
  for (int k = 0; k < 4; ++k) {
    if (!std::isfinite(q[k]))
      throw SensorError(K::Invalid, "pose.orientation", "pose.orientation must be 4 finite numbers [w, x, y, z]");
    n2 += q[k] * q[k];
  }
  const double n = std::sqrt(n2);
  if (!(std::abs(n - 1.0) <= 1e-6))
    throw SensorError(K::Invalid, "pose.orientation",
                      "pose.orientation must be a unit quaternion [w, x, y, z] (norm within 1e-6 of 1)");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(q[0] / n, q[1] / n, q[2] / n, q[3] / n).toRotationMatrix();
  t.translation() = pose.position;
  return t;
}

}  // namespace roadmap::sensors
