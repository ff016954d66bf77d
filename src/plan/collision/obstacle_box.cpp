#include <algorithm>
#include <cmath>

#include "arc_search.h"
#include "roadmap/collision/obstacle_shapes.h"

namespace roadmap {

Box::Box(const Eigen::Vector3d& center, const Eigen::Vector3d& half_extents, const Eigen::Quaterniond& rotation)
    : center_(center), half_(half_extents), R_(rotation.normalized().toRotationMatrix()) {}

double Box::localOutsideDistance(const Eigen::Vector3d& q) const {
  Eigen::Vector3d excess = (q.cwiseAbs() - half_).cwiseMax(0.0);
  return excess.norm();
}

double Box::distanceToPoint(const Eigen::Vector3d& p) const {
  Eigen::Vector3d q = toLocal(p);
  Eigen::Vector3d e = q.cwiseAbs() - half_;
  double inside = e.maxCoeff();
  return inside > 0 ? e.cwiseMax(0.0).norm() : inside;
}

double Box::distanceAndGradient(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  Eigen::Vector3d q = toLocal(p);
  Eigen::Vector3d e = q.cwiseAbs() - half_;
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  double d;
  int face;
  double inside = e.maxCoeff(&face);
  if (inside > 0) {
    Eigen::Vector3d out = e.cwiseMax(0.0);
    d = out.norm();
    for (int i = 0; i < 3; ++i) g[i] = std::copysign(out[i], q[i]) / d;
  } else {
    d = inside;  // the nearest face decides
    g[face] = q[face] < 0 ? -1.0 : 1.0;
  }
  *gradient = R_ * g;
  return d;
}

// In the box frame the squared distance along a segment is a convex piecewise quadratic whose
// pieces change where a coordinate crosses a face plane; each piece is minimized in closed form.
double Box::segmentLowerBound(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const Eigen::Vector3d p = toLocal(a), v = R_.transpose() * (b - a);
  double cuts[8];
  int n = 0;
  cuts[n++] = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (v[i] == 0) continue;
    for (double side : {-half_[i], half_[i]}) {
      double t = (side - p[i]) / v[i];
      if (t > 0 && t < 1) cuts[n++] = t;
    }
  }
  cuts[n++] = 1.0;
  for (int i = 1; i < n; ++i)  // insertion sort of at most 8
    for (int j = i; j > 0 && cuts[j] < cuts[j - 1]; --j) std::swap(cuts[j], cuts[j - 1]);
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k + 1 < n; ++k) {
    const double tm = 0.5 * (cuts[k] + cuts[k + 1]);
    double num = 0, den = 0;
    for (int i = 0; i < 3; ++i) {
      double x = p[i] + tm * v[i];
      double target = x > half_[i] ? half_[i] : x < -half_[i] ? -half_[i] : x;
      if (target == x) continue;  // inside the slab on this piece: no contribution
      num += v[i] * (p[i] - target);
      den += v[i] * v[i];
    }
    double t = den > 0 ? std::clamp(-num / den, cuts[k], cuts[k + 1]) : cuts[k];
    best = std::min(best, localOutsideDistance(p + t * v));
  }
  // Touching or crossing: the signed distance is nowhere below minus the smallest half extent.
  if (best <= 0) return -half_.minCoeff();
  return best - detail::kRoundingSlack;
}

double Box::distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  double apart = segmentLowerBound(a, b);
  if (apart > 0) return apart + detail::kRoundingSlack;
  // The segment meets the box: the midpoint of its part inside (slab clipping) is the deepest
  // point a convex box offers along it up to the faces, and is <= 0.
  const Eigen::Vector3d p = toLocal(a), v = R_.transpose() * (b - a);
  double t0 = 0, t1 = 1;
  for (int i = 0; i < 3; ++i) {
    if (v[i] == 0) continue;
    double ta = (-half_[i] - p[i]) / v[i], tb = (half_[i] - p[i]) / v[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  double tm = t0 <= t1 ? 0.5 * (t0 + t1) : t0;
  return std::min(0.0, distanceToPoint(a + tm * (b - a)));
}

double Box::distanceToArc(const Frame& base, const ArcParams& arc, double L) const {
  return detail::minimizeOverArc(*this, detail::ArcView(base, arc, L), kArcDistanceTolerance);
}

bool Box::arcCloserThan(const Frame& base, const ArcParams& arc, double L, double threshold) const {
  return detail::arcCloserThan(*this, detail::ArcView(base, arc, L), threshold, kArcDistanceTolerance);
}

bool Box::coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const {
  return detail::cornersCloserThan(*this, center, half_edge, margin);
}

}  // namespace roadmap
