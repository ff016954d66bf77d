// References on arms of any number of sections for the planner's tests: motions in actuator space written out,
// clearances by dense sampling (of the reference chain's points, or of exact arc distances), and edge weights
// from the actuator lengths with each section's own r.
#pragma once

#include <algorithm>
#include <cmath>

#include "reference_chain.h"
#include "roadmap/collision/obstacles.h"
#include "roadmap/core/metric.h"
#include "roadmap/model/kinematics.h"

namespace roadmap::testing {

// Step k of n of the straight motion a -> b in actuator lengths.
inline ArmLengths lengthsAlongSections(const ArmLengths& a, const ArmLengths& b, int k, int n) {
  ArmLengths l(a.size());
  for (int s = 0; s < a.size(); ++s)
    for (int c = 0; c < 2; ++c) l[s][c] = a[s][c] + (b[s][c] - a[s][c]) * k / n;
  return l;
}

inline reference::Lengths referenceLengths(const ArmLengths& l) {
  reference::Lengths out;
  for (const SectionLengths& s : l) out.push_back({s[0], s[1]});
  return out;
}

// The smallest distance from the obstacles to `points` + 1 points of every section's backbone and of every joint
// segment, by the reference chain; at least the true distance (the points lie on the arm).
inline double referencePointClearance(const ArmLengths& lengths, const RobotDescription& robot,
                                      const ObstacleList& obstacles, int points) {
  const reference::Lengths l = referenceLengths(lengths);
  const reference::Chain c = reference::chain(l, robot);
  double best = INFINITY;
  for (int i = 0; i < robot.sectionCount(); ++i) {
    const reference::Mat4& end = c.end[i];
    const reference::Vec3 axis = end.block<3, 1>(0, 2);
    const reference::BackbonePoints backbone(c, l, robot, i);
    for (int k = 0; k <= points; ++k) {
      const reference::Vec3 arc = backbone(static_cast<long double>(k) / points);
      const reference::Vec3 joint =
          end.block<3, 1>(0, 3) + axis * (robot.sections[i].sigma * static_cast<long double>(k) / points);
      for (const auto& o : obstacles) {
        best = std::min(best, o->distanceToPoint(arc.cast<double>()));
        if (robot.sections[i].sigma > 0) best = std::min(best, o->distanceToPoint(joint.cast<double>()));
      }
    }
  }
  return best;
}

// The smallest exact obstacle distance to any arc or joint segment minus arm_radius over configurations k / n
// of the motion a -> b.
inline double sampledMotionClearance(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot,
                                     const ObstacleList& obstacles, double arm_radius, int n) {
  double best = INFINITY;
  for (int k = 0; k <= n; ++k) {
    const ArmPose pose = forwardKinematics(lengthsAlongSections(a, b, k, n), robot);
    for (const auto& o : obstacles)
      for (int s = 0; s < robot.sectionCount(); ++s) {
        const SectionGeometry& g = robot.sections[s];
        best = std::min(best, o->distanceToArc(pose.section_base[s], pose.arcs[s], g.L) - arm_radius);
        if (g.sigma > 0) {
          const Frame& e = pose.section_end[s];
          best = std::min(best, o->distanceToSegment(e.p, e.p + g.sigma * e.R.col(2)) - arm_radius);
        }
      }
  }
  return best;
}

// docs/spec.md 4.6 from the lengths: the angles (theta_i, phi_i) of each section with its own r, or the changes of
// all three actuators of every section.
inline double sectionsWeight(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot, Metric metric) {
  double sum = 0;
  for (int i = 0; i < a.size(); ++i) {
    if (metric == Metric::Actuator) {
      const double d1 = a[i][0] - b[i][0], d2 = a[i][1] - b[i][1];
      const double d3 = -(a[i][0] + a[i][1]) + (b[i][0] + b[i][1]);
      sum += d1 * d1 + d2 * d2 + d3 * d3;
    } else {
      const reference::Arc x = reference::arc(a[i][0], a[i][1], robot.sections[i].r);
      const reference::Arc y = reference::arc(b[i][0], b[i][1], robot.sections[i].r);
      const double dt = std::remainder(static_cast<double>(x.theta - y.theta), 2 * M_PI);
      const double dp = static_cast<double>(x.phi - y.phi);
      sum += dt * dt + dp * dp;
    }
  }
  return std::sqrt(sum);
}

}  // namespace roadmap::testing
