// Smooth kinematics for the path refinement: each section parametrised by its bending
// vector w = (u, v) = phi (cos theta, sin theta), which is linear in (l1, l2) and in which
// the section transform is analytic (no singularity at straight sections).
// Templates over D = 2n for an arm of n sections (instantiated for n = 1..kMaxSections);
// precondition of every function: robot.sectionCount() == D / 2. Pure functions; thread-safe.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "roadmap/model/kinematics.h"
#include "roadmap/model/robot.h"

namespace roadmap::refine {

template <int D>
using Bending = std::array<double, D>;  // (u1, v1, ..., un, vn), from the base

// w from the section lengths and back, with each section's r: u = (2 l1 - l2) / (sqrt3 r), v = l2 / r.
template <int D>
Bending<D> bendingOfLengths(const ArmLengths& l, const RobotDescription& robot);
template <int D>
ArmLengths lengthsOfBending(const Bending<D>& w, const RobotDescription& robot);

// Tip position and its Jacobian with respect to w, including the joints (sigma, gamma).
template <int D>
struct TipJet {
  Eigen::Vector3d tip;
  Eigen::Matrix<double, 3, D> J;
};
template <int D>
TipJet<D> tipJet(const Bending<D>& w, const RobotDescription& robot);
template <int D>
Eigen::Vector3d tipOf(const Bending<D>& w, const RobotDescription& robot);  // tipJet(w).tip, cheaper

// The tip tangent (the z axis of the tip frame, docs/spec.md 12.4) and its Jacobian with respect to w.
template <int D>
struct TangentJet {
  Eigen::Vector3d tangent;
  Eigen::Matrix<double, 3, D> J;
};
template <int D>
TangentJet<D> tangentJet(const Bending<D>& w, const RobotDescription& robot);

// Calls f(std::integral_constant<int, D>{}) for D = 2 * sections. Throws std::invalid_argument outside
// 1..kMaxSections.
template <class F>
decltype(auto) withSectionVariables(int sections, F&& f) {
  return withSectionCount(sections, [&](auto n) { return f(std::integral_constant<int, 2 * decltype(n)::value>{}); });
}

}  // namespace roadmap::refine
