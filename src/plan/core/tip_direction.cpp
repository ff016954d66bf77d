#include "roadmap/core/tip_direction.h"

#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace roadmap {

double TipDirection::errorDeg(const Eigen::Vector3d& tangent) const { return angleDeg(tangent, unit); }

TipDirection makeTipDirection(const Eigen::Vector3d& direction, double tolerance_deg) {
  TipDirection d;
  d.unit = direction.normalized();
  d.tolerance_deg = tolerance_deg;
  d.cos_tolerance =
      tolerance_deg >= 180.0 ? -std::numeric_limits<double>::infinity() : std::cos(tolerance_deg * M_PI / 180.0);
  return d;
}

Eigen::Vector3d tipTangentOf(const ArmLengths& lengths, const RobotDescription& robot) {
  return tipTangent(forwardKinematics(lengths, robot));
}

Eigen::Matrix3d tipFrame(const ArmPose& pose, const RobotDescription& robot) {
  const Eigen::Matrix3d& R = pose.section_end.back().R;
  const double gamma = robot.sections.back().gamma;
  if (gamma == 0.0) return R;
  const double c = std::cos(gamma), s = std::sin(gamma);
  Eigen::Matrix3d out = R;
  out.col(0) = c * R.col(0) + s * R.col(1);
  out.col(1) = -s * R.col(0) + c * R.col(1);
  return out;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

}  // namespace roadmap
