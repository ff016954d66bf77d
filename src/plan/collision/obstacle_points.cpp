#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>

#include "arc_search.h"
#include "roadmap/collision/obstacle_shapes.h"

namespace roadmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Sub-curves whose enclosing ball is at most this large (or the reach, if larger) are searched
// point by point; larger ones are bisected first. Metres.
constexpr double kLeafBall = 2e-3;
constexpr int kMaxCurveDepth = 30;
// Where a field exists, sub-curves are bisected on its bounds alone (no tree query) while their
// enclosing ball is larger than this many voxels.
constexpr double kFieldSplitVoxels = 2.0;

struct CloudAdaptor {
  const std::vector<Eigen::Vector3d>* pts;
  size_t kdtree_get_point_count() const { return pts->size(); }
  double kdtree_get_pt(size_t i, size_t dim) const { return (*pts)[i][static_cast<int>(dim)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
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
  ArcPointDistance distance;
  int pieces() const { return view.initialPieces(); }
  Eigen::Vector3d at(double x) const { return view.at(x); }
  double halfChord(double x0, double x1) const { return view.halfChord(x0, x1); }
  double exact(const Eigen::Vector3d& q) const { return distance(q); }
};

struct SegmentCurve {
  Eigen::Vector3d a, b;
  int pieces() const { return 1; }
  Eigen::Vector3d at(double x) const { return a + x * (b - a); }
  double halfChord(double x0, double x1) const { return 0.5 * (x1 - x0) * (b - a).norm() + detail::kRoundingSlack; }
  double exact(const Eigen::Vector3d& q) const { return pointToSegmentDistance(q, a, b); }
};

}  // namespace

class PointCloud::Index {
 public:
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, CloudAdaptor>, CloudAdaptor, 3,
                                                   uint32_t>;
  explicit Index(const std::vector<Eigen::Vector3d>& pts)
      : adaptor_{&pts}, tree_(3, adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(12)) {
    bytes_ = sizeof(*this) + tree_.usedMemory(tree_);
  }
  size_t bytes() const { return bytes_; }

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
  size_t bytes_ = 0;
};

namespace {

// The cheap bounds of a cloud: its field (if any) and its bounding box. bound(p) is a certified
// lower bound of the distance from p to the nearest point centre; *informed says whether the
// field covered p (its bound is then worth refining by bisection).
struct Screen {
  const DistanceField* field;
  const Eigen::AlignedBox3d& box;
  double split_ball;
  double bound(const Eigen::Vector3d& p, bool* informed) const {
    const double outside = box.exteriorDistance(p) - detail::kRoundingSlack;
    const double from_field = field ? field->lowerBound(p) : -kInf;
    *informed = from_field > -kInf;
    return std::max(outside, from_field);
  }
};

Screen screenOf(const PointCloud& cloud) {
  const DistanceField* field = cloud.field();
  return {field, cloud.bounds(), field ? kFieldSplitVoxels * field->voxelSize() : kInf};
}

// A sub-curve [x0, x1] with its end points; its enclosing ball is centred on their midpoint.
struct CurveNode {
  double x0, x1;
  Eigen::Vector3d p0, p1;
  int depth;
};

template <class Curve>
int initialNodes(const Curve& curve, CurveNode* out) {
  const int pieces = curve.pieces();
  Eigen::Vector3d prev = curve.at(0.0);
  for (int k = 0; k < pieces; ++k) {
    Eigen::Vector3d next = curve.at(double(k + 1) / pieces);
    out[pieces - 1 - k] = {double(k) / pieces, double(k + 1) / pieces, prev, next, 0};
    prev = next;
  }
  return pieces;
}

// Both halves of n, the first half last (so that it is taken first from a stack).
template <class Curve>
void bisect(const Curve& curve, const CurveNode& n, CurveNode* out) {
  double xm = 0.5 * (n.x0 + n.x1);
  Eigen::Vector3d pm = curve.at(xm);
  out[0] = {xm, n.x1, pm, n.p1, n.depth + 1};
  out[1] = {n.x0, xm, n.p0, pm, n.depth + 1};
}

// Smallest exact distance from a cloud point to the curve (before the points' radius), best first
// over sub-curves by their lower bound: a sub-curve in ball (c, rho) holds no point closer than
// best unless some point lies within best + rho of c, so it is left out when a lower bound of
// the distance from c to the cloud (the field's, the bounding box's, or the parent's nearest
// point less its radius) reaches best + rho. Leaves measure every point within best + rho of c;
// their ball is 2 mm or a tenth of best, whichever is larger.
// Large sub-curves where the field holds are bisected on its bounds alone, without the tree.
// With a precision (docs/motion.md): a lower bound within it instead of the exact distance. The search
// then also stops once every open sub-curve's bound is within the precision of the best distance found,
// and closes a sub-curve whose nearest point proves it within the precision, without its leaves.
template <class Curve>
double nearestToCurve(const PointCloud::Index& index, const std::vector<Eigen::Vector3d>& pts, const Curve& curve,
                      const Screen& screen, const DistancePrecision& precision = {}, double radius = 0,
                      uint32_t* argmin = nullptr) {
  struct Open {
    CurveNode node;
    double lower;  // lower bound of the distance from the sub-curve to the cloud
    bool informed;
  };
  auto higher = [](const Open& a, const Open& b) { return a.lower > b.lower; };
  std::vector<Open> open;
  CurveNode first[detail::ArcView::kMaxPieces];
  const int pieces = initialNodes(curve, first);
  double delta0;
  // Below a cap the search starts from it (raw: plus the points' radius) and needs no first nearest point.
  uint32_t nearest_point = UINT32_MAX;  // the point of `best` (none below the cap yet)
  double best = precision.cap + radius;
  auto offer = [&](uint32_t i) {
    const double d = curve.exact(pts[i]);
    if (d < best) best = d, nearest_point = i;
  };
  if (!(precision.cap < kInf)) {
    best = kInf;
    offer(static_cast<uint32_t>(index.nearest(0.5 * (first[pieces - 1].p0 + first[0].p1), &delta0)));
  }
  auto push = [&](const CurveNode& n, double centre_lower) {
    const Eigen::Vector3d c = 0.5 * (n.p0 + n.p1);
    bool informed = false;
    const double lower = std::max(screen.bound(c, &informed), centre_lower) - curve.halfChord(n.x0, n.x1);
    if (lower >= best) return;
    open.push_back({n, lower, informed});
    std::push_heap(open.begin(), open.end(), higher);
  };
  for (int k = 0; k < pieces; ++k) push(first[k], -kInf);
  const bool bounded = precision.absolute > 0 || precision.relative > 0 || precision.cap < kInf;
  // The slack a lower bound may keep below `best` (which is at least the distance).
  auto slack = [&] {
    return bounded ? std::max(precision.absolute,
                              std::min(precision.largest, precision.relative * (best - radius - precision.floor)))
                   : 0.0;
  };
  double closed = kInf;  // the smallest lower bound of the sub-curves closed within the precision
  while (!open.empty()) {
    std::pop_heap(open.begin(), open.end(), higher);
    const Open o = open.back();
    open.pop_back();
    if (o.lower >= best - slack()) {  // every sub-curve left is at least as far, or within the precision
      closed = std::min(closed, o.lower);
      break;
    }
    const CurveNode& n = o.node;
    const Eigen::Vector3d c = 0.5 * (n.p0 + n.p1);
    const double rho = curve.halfChord(n.x0, n.x1);
    const bool leaf = rho <= std::max(kLeafBall, 0.1 * best) || n.depth >= kMaxCurveDepth;
    CurveNode halves[2];
    if (o.informed && !leaf && rho > screen.split_ball) {
      bisect(curve, n, halves);
      push(halves[0], -kInf);
      push(halves[1], -kInf);
      continue;
    }
    if (leaf) {
      index.within(c, best + rho, [&](uint32_t i) {
        offer(i);
        return best + rho + detail::kRoundingSlack;
      });
      continue;
    }
    double delta;
    size_t i = index.nearest(c, &delta);
    offer(static_cast<uint32_t>(i));
    if (delta >= best + rho) continue;
    if (bounded && delta - rho - detail::kRoundingSlack >= best - slack()) {
      closed = std::min(closed, delta - rho - detail::kRoundingSlack);
      continue;
    }
    // Each half's centre lies within rho of c, so its nearest point is at least delta - rho away.
    bisect(curve, n, halves);
    push(halves[0], delta - rho - detail::kRoundingSlack);
    push(halves[1], delta - rho - detail::kRoundingSlack);
  }
  if (argmin) *argmin = nearest_point;
  return bounded ? std::min(best, closed) : best;
}

// Whether some cloud point lies closer than `reach` to the curve (exact distances).
// With a field, sub-curves it proves clear are left out without the tree, and large ones whose
// centre it proves clear are bisected on its bounds alone: the same verdict.
template <class Curve>
bool anyWithin(const PointCloud::Index& index, const std::vector<Eigen::Vector3d>& pts, const Curve& curve,
               double reach, const Screen& screen) {
  CurveNode stack[detail::ArcView::kMaxPieces + kMaxCurveDepth + 2];
  int top = initialNodes(curve, stack);
  const double leaf_ball = std::max(kLeafBall, reach);
  // An arc point the field puts within reach of some point decides at once (an exact verdict too).
  auto hitAt = [&](const Eigen::Vector3d& x) { return screen.field && screen.field->upperBound(x) < reach; };
  for (int k = 0; k < top; ++k)
    if (hitAt(stack[k].p0) || hitAt(stack[k].p1)) return true;
  while (top > 0) {
    CurveNode n = stack[--top];
    const Eigen::Vector3d c = 0.5 * (n.p0 + n.p1);
    const double rho = curve.halfChord(n.x0, n.x1);
    const bool leaf = rho <= leaf_ball || n.depth >= kMaxCurveDepth;
    bool informed = false;
    const double centre = screen.bound(c, &informed);
    if (centre - rho >= reach) continue;
    // A centre the field proves clear: its halves likely are too, so bisect without the tree;
    // otherwise the tree's first hit finds a colliding arc at once.
    if (informed && centre >= reach && !leaf && rho > screen.split_ball) {
      bisect(curve, n, stack + top);
      if (hitAt(stack[top].p0)) return true;  // the new midpoint
      top += 2;
      continue;
    }
    bool hit = false, found = false;
    index.within(c, reach + rho + detail::kRoundingSlack, [&](uint32_t i) {
      found = true;
      hit = curve.exact(pts[i]) < reach;
      return hit || !leaf ? -1.0 : reach + rho + detail::kRoundingSlack;
    });
    if (hit) return true;
    if (!found || leaf) continue;
    bisect(curve, n, stack + top);
    if (hitAt(stack[top].p0)) return true;
    top += 2;
  }
  return false;
}

}  // namespace

PointCloud::PointCloud(std::vector<Eigen::Vector3d> points, double radius)
    : PointCloud(std::move(points), radius, DistanceFieldOptions{}) {}

PointCloud::PointCloud(std::vector<Eigen::Vector3d> points, double radius, const DistanceFieldOptions& field)
    : points_(std::move(points)), radius_(radius) {
  if (points_.empty()) return;
  DistanceFieldOptions options = field;
  if (!(options.voxel_size > 0)) options.voxel_size = chooseVoxelSize(radius_, options.arm_radius);
  // The tree and the field are independent: with a pool, both at once (a failure is the caller's).
  std::exception_ptr failed[2];
  runTasks(options.region.isEmpty() ? nullptr : options.pool, 2, [&](size_t task) {
    try {
      if (task == 1) {
        field_ = DistanceField::build(points_, options, kFieldCloudMargin);
        return;
      }
      index_ = std::make_unique<Index>(points_);
      index_bytes_ = index_->bytes();
      for (const Eigen::Vector3d& p : points_) bounds_.extend(p);
    } catch (...) {
      failed[task] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : failed)
    if (e) std::rethrow_exception(e);
}

size_t PointCloud::bytes() const {
  return sizeof(*this) + points_.capacity() * sizeof(Eigen::Vector3d) + index_bytes_ + (field_ ? field_->bytes() : 0);
}

double PointCloud::centreLowerBound(const Eigen::Vector3d& p) const {
  if (points_.empty()) return kInf;
  bool informed;
  return screenOf(*this).bound(p, &informed);
}

bool PointCloud::anyPointWithin(const Eigen::Vector3d& p, double reach) const {
  if (points_.empty() || bounds_.exteriorDistance(p) - detail::kRoundingSlack >= reach) return false;
  bool found = false;
  index_->within(p, reach, [&](uint32_t) {
    found = true;
    return -1.0;
  });
  return found;
}

bool PointCloud::fartherThan(const Eigen::Vector3d& p, double distance) const {
  if (points_.empty() || centreLowerBound(p) >= distance + radius_) return true;
  return !anyPointWithin(p, distance + radius_);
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
  return nearestToCurve(*index_, points_, ArcCurve{detail::ArcView(base, arc, L), ArcPointDistance(base, arc, L)},
                        screenOf(*this)) -
         radius_;
}

bool PointCloud::arcCloserThan(const Frame& base, const ArcParams& arc, double L, double threshold) const {
  // The arc lies within L of its base point: the cheap bounds decide far arcs at once.
  if (points_.empty() || centreLowerBound(base.p) >= L + threshold + radius_) return false;
  return anyWithin(*index_, points_, ArcCurve{detail::ArcView(base, arc, L), ArcPointDistance(base, arc, L)},
                   threshold + radius_, screenOf(*this));
}

double PointCloud::arcDistanceLowerBound(const Frame& base, const ArcParams& arc, double L,
                                         const DistancePrecision& precision) const {
  if (points_.empty()) return kInf;
  return nearestToCurve(*index_, points_, ArcCurve{detail::ArcView(base, arc, L), ArcPointDistance(base, arc, L)},
                        screenOf(*this), precision, radius_) -
         radius_;
}

std::optional<NearestBall> PointCloud::nearestBallToArc(const Frame& base, const ArcParams& arc, double L,
                                                        double cap) const {
  NearestBall ball;
  if (points_.empty()) return ball;
  DistancePrecision below;
  below.cap = cap;
  uint32_t nearest = UINT32_MAX;
  nearestToCurve(*index_, points_, ArcCurve{detail::ArcView(base, arc, L), ArcPointDistance(base, arc, L)},
                 screenOf(*this), below, radius_, &nearest);
  if (nearest == UINT32_MAX) return ball;
  ball.within = true;
  ball.centre = points_[nearest];
  ball.radius = radius_;
  return ball;
}

double PointCloud::segmentDistanceLowerBound(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                             const DistancePrecision& precision) const {
  if (points_.empty()) return kInf;
  return nearestToCurve(*index_, points_, SegmentCurve{a, b}, screenOf(*this), precision, radius_) - radius_;
}

double PointCloud::distanceToSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  if (points_.empty()) return kInf;
  return nearestToCurve(*index_, points_, SegmentCurve{a, b}, screenOf(*this)) - radius_;
}

// A cube is covered when one point's ball holds it whole, or each of its eight halves is
// covered; the halving stops where even a ball around a half's centre could not hold it.
bool PointCloud::coversBoxAt(const Eigen::Vector3d& center, double half_edge, double reach, int depth) const {
  if (centreLowerBound(center) >= reach) return false;
  double d;
  nearest(center, &d);
  if (!(d < reach)) return false;  // the centre itself is not covered
  if (d + std::sqrt(3.0) * half_edge < reach) return true;
  const double h = 0.5 * half_edge;
  if (depth >= 2 || !(std::sqrt(3.0) * h < reach)) return false;
  for (int k = 0; k < 8; ++k)
    if (!coversBoxAt(center + h * Eigen::Vector3d(k & 1 ? 1 : -1, k & 2 ? 1 : -1, k & 4 ? 1 : -1), h, reach, depth + 1))
      return false;
  return true;
}

bool PointCloud::coversBox(const Eigen::Vector3d& center, double half_edge, double margin) const {
  if (points_.empty()) return false;
  return coversBoxAt(center, half_edge, radius_ + margin, 0);
}

}  // namespace roadmap
