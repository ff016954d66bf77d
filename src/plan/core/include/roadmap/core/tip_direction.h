// The tip's direction (docs/spec.md 12.4): the tip tangent is the last section's end tangent, the z axis
// of the tip frame (docs/spec.md 1: R^3 = R^2 R_3, whose joint Rz(gamma) leaves the z axis unchanged).
// A goal direction asks that tangent within a tolerance of a unit vector. Pure; thread-safe.
#pragma once

#include <Eigen/Core>

#include "roadmap/model/kinematics.h"
#include "roadmap/model/robot.h"

namespace roadmap {

struct TipDirection {
  Eigen::Vector3d unit = Eigen::Vector3d::UnitZ();  // normalized
  double tolerance_deg = 10.0;                      // in (0, 180]
  double cos_tolerance = 0.0;                       // cos(tolerance); -inf at 180 degrees (every tangent)

  // The one test of "within the tolerance": t . d >= cos(tolerance), t a unit tangent.
  bool accepts(const Eigen::Vector3d& tangent) const { return tangent.dot(unit) >= cos_tolerance; }
  // The angle between the tangent and the asked direction, degrees in [0, 180].
  double errorDeg(const Eigen::Vector3d& tangent) const;
};

constexpr double kDefaultDirectionToleranceDeg = 10.0;

// direction: finite, non-zero (normalized here); tolerance_deg in (0, 180].
TipDirection makeTipDirection(const Eigen::Vector3d& direction, double tolerance_deg);

// The tip tangent of a pose (unit; bit-identical for a roadmap configuration's precomputed pose and
// forwardKinematics up to their own rounding).
inline Eigen::Vector3d tipTangent(const ArmPose& pose) { return pose.section_end.back().R.col(2); }
Eigen::Vector3d tipTangentOf(const ArmLengths& lengths, const RobotDescription& robot);

// The tip frame of the model: columns normal (x), binormal (y), tangent (z); the end frame of the last
// section followed by its joint rotation Rz(gamma).
Eigen::Matrix3d tipFrame(const ArmPose& pose, const RobotDescription& robot);

// The angle between two vectors, degrees in [0, 180] (atan2 of the cross and dot products: accurate near 0).
double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace roadmap
