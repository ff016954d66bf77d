#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "plan/arc_search.h"
#include "roadmap/obstacle_shapes.h"

namespace roadmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Sub-curves whose enclosing ball is at most this large (or the reach, if larger) are searched
// point by point; larger ones are bisected first. Metres.
constexpr double kLeafBall = 2e-3;
constexpr int kMaxCurveDepth = 30;

struct CloudAdaptor {
  const std::vector<Eigen::Vector3d>* pts;
  size_t kdtree_get_point_count() const { return pts->size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return (*pts)[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const { return false; }
};

// A nanoflann result set that hands each point within the current radius to `visit`, which
// returns the new radius (it may shrink) or a negative value to stop the search.
template <class Visit>
struct VisitorSet {
  Visit& visit;
  double worst2;
  size_t size() const { return 0; }
  bool full() const { return true; }
  double worstDist() const { return worst2; }
  bool addPoint(double, uint32_t i) {
    double r = visit(i);
    if (r < 0) return false;
    worst2 = r * r;
    return true;
  }
};

// The section arc as a curve: enclosing balls of sub-arcs and the exact distance to the arc.
struct ArcCurve {
  detail::ArcView view;
  const Frame& base;
  const ArcParams& arc;
  double L;
  int pieces() const { return view.initialPieces(); }
  void ball(double x0, double x1, Eigen::Vector3d* c, double* rho) const {
    *c = 0.5 * (view.at(x0) + view.at(x1));
    *rho = view.halfChord(x0, x1);
  }
  double exact(const Eigen::Vector3d& q) const { return pointToArcDistance(q, base, arc, L); }
};

struct SegmentCurve {
  Eigen::Vector3d a, b;
  int pieces() const { return 1; }
  void ball(double x0, double x1, Eigen::Vector3d* c, double* rho) const {
    *c = a + (0.5 * (x0 + x1)) * (b - a);
    *rho = 0.5 * (x1 - x0) * (b - a).norm() + detail::kRoundingSlack;
  }
  double exact(const Eigen::Vector3d& q) const { return pointToSegmentDistance(q, a, b); }
};

}  // namespace

class PointCloud::Index {
 public:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>, CloudAdaptor,
                                                   3, uint32_t>;
  explicit Index(const std::vector<Eigen::Vector3d>& pts)
      : adaptor_{&pts}, tree_(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(12)) {}

  size_t nearest(const Eigen::Vector3d& q, double* distance) const {
    uint32_t idx = 0;
    double d2 = kInf;
    nanoflann::KNNResultSet<double, uint32_t> rs(1);
    rs.init(&idx, &d2);
    tree_.findNeighbors(rs, q.data(), nanoflann::SearchParams());
    *distance = std::sqrt(d2);
    return idx;
  }
  template <class Visit>
  void within(const Eigen::Vector3d& q, double radius, Visit&& visit) const {
    VisitorSet<Visit> rs{visit, radius * radius};
    tree_.findNeighbors(rs, q.data(), nanoflann::SearchParams());
  }

 private:
  CloudAdaptor adaptor_;
  Tree tree_;
};

namespace {

struct CurveNode {
  double x0, x1;
  int depth;
};

// Smallest exact distance from a cloud point to the curve (before the points' radius), by
// bisection: a sub-curve in ball (c, rho) is left out when no point lies within best + rho of c.
template <class Curve>
double nearestToCurve(const PointCloud::Index& index, const std::vector<Eigen::Vector3d>& pts, const Curve& curve) {
  std::vector<CurveNode> stack;
  const int pieces = curve.pieces();
  for (int k = pieces - 1; k >= 0; --k) stack.push_back({double(k) / pieces, double(k + 1) / pieces, 0});
  Eigen::Vector3d c0;
  double rho0, delta0;
  curve.ball(0.0, 1.0, &c0, &rho0);
  double best = curve.exact(pts[index.nearest(c0, &delta0)]);
  while (!stack.empty()) {
    CurveNode n = stack.back();
    stack.pop_back();
    Eigen::Vector3d c;
    double rho;
    curve.ball(n.x0, n.x1, &c, &rho);
    if (rho <= std::max(kLeafBall, 0.1 * best) || n.depth >= kMaxCurveDepth) {
      index.within(c, best + rho, [&](uint32_t i) {
        best = std::min(best, curve.exact(pts[i]));
        return best + rho + detail::kRoundingSlack;
      });
      continue;
    }
    double delta;
    size_t i = index.nearest(c, &delta);
    best = std::min(best, curve.exact(pts[i]));
    if (delta >= best + rho) continue;
    double xm = 0.5 * (n.x0 + n.x1);
    stack.push_back({xm, n.x1, n.depth + 1});
    stack.push_back({n.x0, xm, n.depth + 1});
  }
  return best;
}

// Whether some cloud point lies closer than `reach` to the curve (exact distances).
template <class Curve>
bool anyWithin(const PointCloud::Index& index, const std::vector<Eigen::Vector3d>& pts, const Curve& curve,
               double reach) {
  CurveNode stack[detail::ArcView::kMaxPieces + kMaxCurveDepth + 2];
  int top = 0;
  const int pieces = curve.pieces();
  for (int k = pieces - 1; k >= 0; --k) stack[top++] = {double(k) / pieces, double(k + 1) / pieces, 0};
  while (top > 0) {
    CurveNode n = stack[--top];
    Eigen::Vector3d c;
    double rho;
    curve.ball(n.x0, n.x1, &c, &rho);
    const bool leaf = rho <= std::max(kLeafBall, reach) || n.depth >= kMaxCurveDepth;
    bool hit = false, found = false;
    index.within(c, reach + rho + detail::kRoundingSlack, [&](uint32_t i) {
      found = true;
      hit = curve.exact(pts[i]) < reach;
      return hit || !leaf ? -1.0 : reach + rho + detail::kRoundingSlack;
    });
    if (hit) return true;
    if (!found || leaf) continue;
    double xm = 0.5 * (n.x0 + n.x1);
    stack[top++] = {xm, n.x1, n.depth + 1};
    stack[top++] = {n.x0, xm, n.depth + 1};
  }
  return false;
}

}  // namespace

PointCloud::PointCloud(std::vector<Eigen::Vector3d> points, double radius)
    : points_(std::move(points)), radius_(radius) {
  if (!points_.empty()) index_ = std::make_unique<Index>(points_);
}

PointCloud::~PointCloud() = default;

size_t PointCloud::nearest(const Eigen::Vector3d& p, double* distance) const { return index_->nearest(p, distance); }

double PointCloud::distanceToPoint(const Eigen::Vector3d& p) const {
  if (points_.empty()) return kInf;
  double d;
  nearest(p, &d);
  return d - radius_;
}

double PointCloud::distanceAndGradient(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  *gradient = Eigen::Vector3d::UnitZ();
  if (points_.empty()) return kInf;
  double d;
  Eigen::Vector3d v = p - points_[nearest(p, &d)];
  if (d > 0) *gradient = v / d;
  return d - radius_;
}

double PointCloud::distanceToArc(const Frame& base, const ArcParams& arc, double L) const {
  if (points_.empty()) return kInf;
  return nearestToCurve(*index_, points_, ArcCurve{detail::ArcView(base, arc, L), base, arc, L}) - radius_;
}

bool PointCloud::arcCloserThan(const Frame& base, const ArcParams& arc, double L, double threshold) const {
  if (points_.empty()) return false;
  return anyWithin(*index_, points_, ArcCurve{detail::ArcView(base, arc, L), base, arc, L}, threshold + radius_);
}

double PointCloud::distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  if (points_.empty()) return kInf;
  return nearestToCurve(*index_, points_, SegmentCurve{a, b}) - radius_;
}

// A cube is covered when one point's ball holds it whole, or each of its eight halves is
// covered; the halving stops where even a ball around a half's centre could not hold it.
bool PointCloud::coversBoxAt(const Eigen::Vector3d& center, double half_edge, double reach, int depth) const {
  double d;
  nearest(center, &d);
  if (!(d < reach)) return false;  // the centre itself is not covered
  if (d + std::sqrt(3.0) * half_edge < reach) return true;
  const double h = 0.5 * half_edge;
  if (depth >= 2 || !(std::sqrt(3.0) * h < reach)) return false;
  for (int k = 0; k < 8; ++k)
    if (!coversBoxAt(center + h * Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1), h, reach,
                     depth + 1))
      return false;
  return true;
}

bool PointCloud::coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const {
  if (points_.empty()) return false;
  return coversBoxAt(center, half_edge, radius_ + margin, 0);
}

}  // namespace roadmap
