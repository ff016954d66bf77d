// Constant-curvature kinematics of docs/spec.md 1 (paper eqs. 3, 4, 6 with the
// Rz(-theta) fix). Pure functions; thread-safe.
#pragma once

#include <array>

#include <Eigen/Core>

#include "roadmap/model/robot.h"

namespace roadmap {

struct ArcParams {
  double theta = 0.0;  // bending plane angle from +X, in (-pi, pi]
  double phi = 0.0;    // subtended angle, >= 0; lambda = L / phi
};

// A rigid transform x -> R x + p.
struct Frame {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

// Section lengths (l1, l2) of one section; l3 = -(l1 + l2).
using SectionLengths = std::array<double, 2>;
using ArmLengths = PerSection<SectionLengths>;  // one pair a section, from the base

ArcParams arcFromLengths(double l1, double l2, double r);

// (1 - cos x) / x and sin(x) / x, exact to double precision, finite at 0.
double versineOverX(double x);
double sincX(double x);

// Backbone point at arc fraction xi in the section's base frame.
Eigen::Vector3d sectionPoint(const ArcParams& arc, double L, double xi);

// Closed form of Rz(theta) Px(lambda) Ry(xi phi) Px(-lambda) Rz(-theta), followed at
// xi = 1 (with_joint) by the joint Pz(sigma) Rz(gamma).
Frame sectionTransform(const ArcParams& arc, const SectionGeometry& section, double xi, bool with_joint);

// base * local, with a fixed operation order: the builder and every query call
// these two, so a tip is bit-identical wherever it is computed.
inline Eigen::Vector3d applyFrame(const Frame& f, const Eigen::Vector3d& v) {
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) out[i] = f.p[i] + ((f.R(i, 0) * v[0] + f.R(i, 1) * v[1]) + f.R(i, 2) * v[2]);
  return out;
}
inline Frame composeFrames(const Frame& base, const Frame& local) {
  Frame out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      out.R(i, j) = (base.R(i, 0) * local.R(0, j) + base.R(i, 1) * local.R(1, j)) + base.R(i, 2) * local.R(2, j);
  out.p = applyFrame(base, local.p);
  return out;
}

// The arm in one configuration: the base frame of each section (world frame for
// section 1) and the tip.
struct ArmPose {
  PerSection<ArcParams> arcs;
  PerSection<Frame> section_base;  // frame in which section i's arc is expressed
  PerSection<Frame> section_end;   // section_base[i] * T_i(1) without the joint
  Eigen::Vector3d tip;
};

// Precondition: lengths.size() == robot.sectionCount().
ArmPose forwardKinematics(const ArmLengths& lengths, const RobotDescription& robot);

// Points along the whole backbone in world frame: per section, xi = k / per_section
// for k = 1..per_section (the base point of section 1 is the origin).
std::vector<Eigen::Vector3d> backbonePoints(const ArmPose& pose, const RobotDescription& robot, int per_section);

}  // namespace roadmap
