// Smooth kinematics for the path refinement: each section parametrised by its bending
// vector w = (u, v) = phi (cos theta, sin theta), which is linear in (l1, l2) and in which
// the section transform is analytic (no singularity at straight sections).
// Pure functions; thread-safe.
#pragma once

#include <array>

#include <Eigen/Core>

#include "roadmap/model/kinematics.h"
#include "roadmap/model/robot.h"

namespace roadmap::refine {

using Bending = std::array<double, 2 * kSections>;  // (u1, v1, u2, v2, u3, v3)

// w from the section lengths and back: u = (2 l1 - l2) / (sqrt3 r), v = l2 / r.
Bending bendingOfLengths(const ArmLengths& l, double r);
ArmLengths lengthsOfBending(const Bending& w, double r);

// Tip position and its Jacobian with respect to w, including the joints (sigma, gamma).
struct TipJet {
  Eigen::Vector3d tip;
  Eigen::Matrix<double, 3, 2 * kSections> J;
};
TipJet tipJet(const Bending& w, const RobotDescription& robot);
Eigen::Vector3d tipOf(const Bending& w, const RobotDescription& robot);  // tipJet(w).tip, cheaper

// The tip tangent (the z axis of the tip frame, docs/spec.md 12.4) and its Jacobian with respect to w.
struct TangentJet {
  Eigen::Vector3d tangent;
  Eigen::Matrix<double, 3, 2 * kSections> J;
};
TangentJet tangentJet(const Bending& w, const RobotDescription& robot);

}  // namespace roadmap::refine
