#include <algorithm>
#include <cmath>

#include "arc_search.h"
#include "roadmap/collision/obstacle_shapes.h"

namespace roadmap {

// |p0 + s u - q0 - t v|^2 is a convex quadratic on the unit square: its minimum is the interior
// stationary point when that lies inside, else on an edge, where it is a point-segment distance.
double segmentToSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                                const Eigen::Vector3d& q1) {
  const Eigen::Vector3d u = p1 - p0, v = q1 - q0, w = p0 - q0;
  double best = std::min({pointToSegmentDistance(p0, q0, q1), pointToSegmentDistance(p1, q0, q1),
                          pointToSegmentDistance(q0, p0, p1), pointToSegmentDistance(q1, p0, p1)});
  const double uu = u.dot(u), vv = v.dot(v), uv = u.dot(v), uw = u.dot(w), vw = v.dot(w);
  const double det = uu * vv - uv * uv;
  if (det > 1e-12 * uu * vv && det > 0) {
    double s = (uv * vw - vv * uw) / det, t = (uu * vw - uv * uw) / det;
    if (s > 0 && s < 1 && t > 0 && t < 1) best = std::min(best, (w + s * u - t * v).norm());
  }
  return best;
}

double Capsule::distanceToPoint(const Eigen::Vector3d& p) const { return pointToSegmentDistance(p, a_, b_) - radius_; }

double Capsule::distanceAndGradient(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  Eigen::Vector3d ab = b_ - a_;
  double len2 = ab.squaredNorm();
  double t = len2 > 0 ? std::clamp((p - a_).dot(ab) / len2, 0.0, 1.0) : 0.0;
  Eigen::Vector3d v = p - (a_ + t * ab);
  double n = v.norm();
  *gradient = n > 0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::UnitZ();
  return n - radius_;
}

double Capsule::distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return segmentToSegmentDistance(a, b, a_, b_) - radius_;
}

double Capsule::distanceToArc(const Frame& base, const ArcParams& arc, double L) const {
  if (a_ == b_) return pointToArcDistance(a_, base, arc, L) - radius_;  // a sphere: exact
  return detail::minimizeOverArc(*this, detail::ArcView(base, arc, L), kArcDistanceTolerance);
}

bool Capsule::arcCloserThan(const Frame& base, const ArcParams& arc, double L, double threshold) const {
  if (a_ == b_) return pointToArcDistance(a_, base, arc, L) - radius_ < threshold;
  return detail::arcCloserThan(*this, detail::ArcView(base, arc, L), threshold, kArcDistanceTolerance);
}

bool Capsule::coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const {
  return detail::cornersCloserThan(*this, center, half_edge, margin);
}

}  // namespace roadmap
