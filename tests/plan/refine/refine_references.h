// Independent references for the refinement's tests over arms of any section count: docs/spec.md 1's
// transforms as 4x4 matrices, its curve parameters, and 4.6's costs, all from the lengths and the robot alone.
#pragma once

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "roadmap/core/metric.h"
#include "roadmap/model/kinematics.h"
#include "roadmap/model/robot.h"

namespace roadmap::refine_references {

inline Eigen::Matrix4d rotZ(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = std::cos(a), m(0, 1) = -std::sin(a), m(1, 0) = std::sin(a), m(1, 1) = std::cos(a);
  return m;
}
inline Eigen::Matrix4d rotY(double a) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = std::cos(a), m(0, 2) = std::sin(a), m(2, 0) = -std::sin(a), m(2, 2) = std::cos(a);
  return m;
}
inline Eigen::Matrix4d shift(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 3) = x, m(1, 3) = y, m(2, 3) = z;
  return m;
}

// T_i(xi) = Rz(theta) Px(lambda) Ry(xi phi) Px(-lambda) Rz(-theta), then at xi = 1 the joint Pz(sigma) Rz(gamma).
inline Eigen::Matrix4d referenceSection(double theta, double phi, const SectionGeometry& g, double xi, bool joint) {
  Eigen::Matrix4d t;
  if (phi == 0) {
    t = shift(0, 0, g.L * xi);
  } else {
    const double lambda = g.L / phi;
    t = rotZ(theta) * shift(lambda, 0, 0) * rotY(xi * phi) * shift(-lambda, 0, 0) * rotZ(-theta);
  }
  return joint ? Eigen::Matrix4d(t * shift(0, 0, g.sigma) * rotZ(g.gamma)) : t;
}

// The curve parameters of docs/spec.md 1 from a section's lengths.
inline void specArc(double l1, double l2, double r, double& theta, double& phi) {
  theta = l1 == 0 && l2 == 0 ? 0.0 : std::atan2(std::sqrt(3.0) * l2, 2 * l1 - l2);
  phi = 2 * std::sqrt(l1 * l1 - l1 * l2 + l2 * l2) / (r * std::sqrt(3.0));
}

// The tip frame from the bending vector w = phi (cos theta, sin theta) of each section.
inline Eigen::Matrix4d referenceTipOfBending(const double* w, const RobotDescription& robot) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < robot.sectionCount(); ++i) {
    const double u = w[2 * i], v = w[2 * i + 1];
    t = t * referenceSection(std::atan2(v, u), std::hypot(u, v), robot.sections[i], 1.0, true);
  }
  return t;
}

inline Eigen::Matrix4d referenceTipOfLengths(const ArmLengths& l, const RobotDescription& robot) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < robot.sectionCount(); ++i) {
    double theta, phi;
    specArc(l[i][0], l[i][1], robot.sections[i].r, theta, phi);
    t = t * referenceSection(theta, phi, robot.sections[i], 1.0, true);
  }
  return t;
}

// Points along the backbone (arcs and joint offsets), densely.
inline std::vector<Eigen::Vector3d> referenceBackbone(const ArmLengths& l, const RobotDescription& robot,
                                                      int per_section) {
  std::vector<Eigen::Vector3d> out;
  Eigen::Matrix4d base = Eigen::Matrix4d::Identity();
  for (int i = 0; i < robot.sectionCount(); ++i) {
    const SectionGeometry& g = robot.sections[i];
    double theta, phi;
    specArc(l[i][0], l[i][1], g.r, theta, phi);
    for (int k = 0; k <= per_section; ++k)
      out.push_back((base * referenceSection(theta, phi, g, double(k) / per_section, false)).block<3, 1>(0, 3));
    const Eigen::Matrix4d end = base * referenceSection(theta, phi, g, 1.0, false);
    for (int k = 1; k <= 4 && g.sigma > 0; ++k) out.push_back((end * shift(0, 0, g.sigma * k / 4)).block<3, 1>(0, 3));
    base = base * referenceSection(theta, phi, g, 1.0, true);
  }
  return out;
}

// docs/spec.md 4.6 from the lengths: per section (theta, phi), thetas the short way, or the three length changes.
inline double referenceCost(const std::vector<ArmLengths>& path, const RobotDescription& robot, Metric metric) {
  double cost = 0;
  for (size_t k = 1; k < path.size(); ++k) {
    double sum = 0;
    for (int i = 0; i < robot.sectionCount(); ++i) {
      const double a1 = path[k - 1][i][0], a2 = path[k - 1][i][1], b1 = path[k][i][0], b2 = path[k][i][1];
      if (metric == Metric::Actuator) {
        const double d3 = (b1 + b2) - (a1 + a2);
        sum += (b1 - a1) * (b1 - a1) + (b2 - a2) * (b2 - a2) + d3 * d3;
      } else {
        double ta, pa, tb, pb;
        specArc(a1, a2, robot.sections[i].r, ta, pa);
        specArc(b1, b2, robot.sections[i].r, tb, pb);
        const double dt = std::remainder(tb - ta, 2 * M_PI);
        sum += dt * dt + (pb - pa) * (pb - pa);
      }
    }
    cost += std::sqrt(sum);
  }
  return cost;
}

// Step k of n of the straight motion a -> b in actuator lengths, written out.
inline ArmLengths lengthsAlong(const ArmLengths& a, const ArmLengths& b, int k, int n) {
  ArmLengths l(a.size());
  for (int s = 0; s < a.size(); ++s)
    for (int c = 0; c < 2; ++c) l[s][c] = a[s][c] + (b[s][c] - a[s][c]) * k / n;
  return l;
}

}  // namespace roadmap::refine_references
