// Independent references on the arm's geometry for the planner's tests: distances by dense sampling through the
// Obstacle interface (only its point distance is trusted) and the tip tangent by the spec's own formula.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "roadmap/collision/obstacles.h"
#include "roadmap/model/kinematics.h"

namespace roadmap::testing {

// Step k of n of the straight motion a -> b in actuator lengths, written out (not through interpolateLengths).
inline ArmLengths lengthsAlong(const ArmLengths& a, const ArmLengths& b, int k, int n) {
  ArmLengths l(a.size());
  for (int s = 0; s < a.size(); ++s)
    for (int c = 0; c < 2; ++c) l[s][c] = a[s][c] + (b[s][c] - a[s][c]) * k / n;
  return l;
}

// Distance from an obstacle to the arm, by dense sampling of every arc and joint segment.
inline double sampledClearance(const ArmPose& pose, const RobotDescription& robot, const Obstacle& o, int n = 2000) {
  double best = 1e300;
  for (int i = 0; i < robot.sectionCount(); ++i) {
    const SectionGeometry& g = robot.sections[i];
    for (int k = 0; k <= n; ++k)
      best = std::min(
          best, o.distanceToPoint(applyFrame(pose.section_base[i], sectionPoint(pose.arcs[i], g.L, double(k) / n))));
    const Frame& e = pose.section_end[i];
    if (g.sigma > 0)
      for (int k = 0; k <= n; ++k) best = std::min(best, o.distanceToPoint(e.p + g.sigma * double(k) / n * e.R.col(2)));
  }
  return best;
}

// The tip tangent by docs/spec.md 1: the third column of R(1) = (c sin phi, s sin phi, cos phi) in the last
// section's base frame, not through the planner's helpers.
inline Eigen::Vector3d referenceTangent(const ArmLengths& l, const RobotDescription& robot) {
  ArmPose pose = forwardKinematics(l, robot);
  const ArcParams& a = pose.arcs.back();
  Eigen::Vector3d local(std::cos(a.theta) * std::sin(a.phi), std::sin(a.theta) * std::sin(a.phi), std::cos(a.phi));
  return pose.section_base[pose.arcs.size() - 1].R * local;
}

inline double referenceAngleDeg(const Eigen::Vector3d& t, const Eigen::Vector3d& d) {
  return std::acos(std::clamp(t.dot(d) / (t.norm() * d.norm()), -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace roadmap::testing
