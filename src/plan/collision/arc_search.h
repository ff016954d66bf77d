// Certified branch and bound over a section arc for convex obstacles (box, capsule), and the
// sub-arc geometry the point cloud search shares. Derivations: docs/obstacles.md.
// Pure functions of their arguments; thread-safe.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "roadmap/collision/obstacles.h"
#include "roadmap/model/kinematics.h"

namespace roadmap::detail {

// Rounding allowance added to every lower bound (the arithmetic is exact up to a few ulps of ~1 m).
constexpr double kRoundingSlack = 1e-12;

// One section arc in world coordinates, parametrized by the arc fraction xi in [0, 1].
class ArcView {
 public:
  ArcView(const Frame& base, const ArcParams& arc, double L)
      : base_(base), phi_(arc.phi), L_(L), c_(std::cos(arc.theta)), s_(std::sin(arc.theta)) {}

  Eigen::Vector3d at(double xi) const {
    double a = xi * phi_;
    double radial = L_ * xi * versineOverX(a);
    return applyFrame(base_, Eigen::Vector3d(radial * c_, radial * s_, L_ * xi * sincX(a)));
  }
  // Sub-arc [x0, x1] (angle at most pi): every point lies within sagitta() of its chord and
  // within halfChord() of the chord's midpoint (the chord is a diameter of an enclosing ball).
  double sagitta(double x0, double x1) const {
    double half = 0.5 * (x1 - x0) * phi_;
    return 0.5 * L_ * (x1 - x0) * versineOverX(half) + kRoundingSlack;
  }
  double halfChord(double x0, double x1) const {
    return 0.5 * L_ * (x1 - x0) * sincX(0.5 * (x1 - x0) * phi_) + kRoundingSlack;
  }
  // Number of equal initial pieces so that each subtends at most pi (sections bend far less
  // than 32 pi; beyond that the bounds would not hold, hence the precondition on robots).
  int initialPieces() const { return std::clamp(static_cast<int>(std::ceil(phi_ / M_PI)), 1, kMaxPieces); }
  static constexpr int kMaxPieces = 32;
  double phi() const { return phi_; }

 private:
  const Frame& base_;
  double phi_, L_, c_, s_;
};

// Depth cap of the bisection (a sub-arc of 2^-40 of a section is far below any tolerance).
constexpr int kMaxArcDepth = 40;

// Shape must provide
//   double distanceToPoint(const Eigen::Vector3d&) const;  // signed distance, 1-Lipschitz, convex
//   double segmentLowerBound(a, b) const;                 // <= min of distanceToPoint over segment a-b
// minimizeOverArc returns a lower bound within `tolerance` of the minimum over the arc when it is
// positive, and a value <= 0 when the arc meets the shape.
template <class Shape>
double minimizeOverArc(const Shape& shape, const ArcView& arc, double tolerance) {
  struct Node {
    double x0, x1, lower;
    Eigen::Vector3d p0, p1;
    int depth;
  };
  Node stack[ArcView::kMaxPieces + 2 * kMaxArcDepth + 2];
  int top = 0;
  double upper = std::numeric_limits<double>::infinity();
  double capped = upper;  // lower bounds of nodes left at the depth cap
  const int pieces = arc.initialPieces();
  Eigen::Vector3d prev = arc.at(0.0);
  upper = std::min(upper, shape.distanceToPoint(prev));
  for (int k = 0; k < pieces; ++k) {
    double x0 = double(k) / pieces, x1 = double(k + 1) / pieces;
    Eigen::Vector3d next = arc.at(x1);
    upper = std::min(upper, shape.distanceToPoint(next));
    stack[top++] = {x0, x1, shape.segmentLowerBound(prev, next) - arc.sagitta(x0, x1), prev, next, 0};
    prev = next;
  }
  while (top > 0) {
    if (upper < 0) return upper;
    Node n = stack[--top];
    if (n.lower >= upper - tolerance) continue;
    if (n.depth >= kMaxArcDepth) {
      capped = std::min(capped, n.lower);
      continue;
    }
    double xm = 0.5 * (n.x0 + n.x1);
    Eigen::Vector3d pm = arc.at(xm);
    upper = std::min(upper, shape.distanceToPoint(pm));
    Node a{n.x0, xm, shape.segmentLowerBound(n.p0, pm) - arc.sagitta(n.x0, xm), n.p0, pm, n.depth + 1};
    Node b{xm, n.x1, shape.segmentLowerBound(pm, n.p1) - arc.sagitta(xm, n.x1), pm, n.p1, n.depth + 1};
    // Deeper first on the more promising child keeps the stack at one node per level plus pieces.
    if (a.lower < b.lower) std::swap(a, b);
    if (a.lower < upper - tolerance) stack[top++] = a;
    if (b.lower < upper - tolerance) stack[top++] = b;
  }
  return upper < 0 ? upper : std::min(upper - tolerance, capped);
}

// True when the arc comes closer than `threshold` to the shape; also true when it cannot be
// decided to within `tolerance` (conservative).
template <class Shape>
bool arcCloserThan(const Shape& shape, const ArcView& arc, double threshold, double tolerance) {
  struct Node {
    double x0, x1;
    Eigen::Vector3d p0, p1;
    int depth;
  };
  Node stack[ArcView::kMaxPieces + 2 * kMaxArcDepth + 2];
  int top = 0;
  const int pieces = arc.initialPieces();
  Eigen::Vector3d prev = arc.at(0.0);
  if (shape.distanceToPoint(prev) < threshold) return true;
  for (int k = 0; k < pieces; ++k) {
    double x1 = double(k + 1) / pieces;
    Eigen::Vector3d next = arc.at(x1);
    if (shape.distanceToPoint(next) < threshold) return true;
    stack[top++] = {double(k) / pieces, x1, prev, next, 0};
    prev = next;
  }
  while (top > 0) {
    Node n = stack[--top];
    double sag = arc.sagitta(n.x0, n.x1);
    if (shape.segmentLowerBound(n.p0, n.p1) - sag >= threshold) continue;
    // The sub-arc lies within sag of its chord: its minimum is below threshold + 2 sag.
    if (2 * sag <= tolerance || n.depth >= kMaxArcDepth) return true;
    double xm = 0.5 * (n.x0 + n.x1);
    Eigen::Vector3d pm = arc.at(xm);
    if (shape.distanceToPoint(pm) < threshold) return true;
    stack[top++] = {xm, n.x1, pm, n.p1, n.depth + 1};
    stack[top++] = {n.x0, xm, n.p0, pm, n.depth + 1};
  }
  return false;
}

// A convex shape's coversBox: its signed distance is convex, so the maximum over the cube is at a corner.
template <class Shape>
bool cornersCloserThan(const Shape& shape, const Eigen::Vector3d& center, double half_edge, double margin) {
  for (int k = 0; k < 8; ++k) {
    Eigen::Vector3d corner = center + half_edge * Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1);
    if (!(shape.distanceToPoint(corner) < margin)) return false;
  }
  return true;
}

}  // namespace roadmap::detail
