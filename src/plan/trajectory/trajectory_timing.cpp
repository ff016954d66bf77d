// Time-optimal parameterization along a blended path, after TOPP-RA (Pham & Pham 2018):
// a backward pass computes, per grid node, the largest squared path speed from which the
// path can still be finished within the limits; a forward pass then takes the largest
// admissible path acceleration on every interval.
//
// The limits are enforced exactly, not only at the nodes: on an interval the path
// acceleration u is constant, so the squared speed x = sdot^2 is linear in s, and so is
// every actuator acceleration q'(s) u + q'' x(s) (q' is linear in s on a piece, q''
// constant). Bounding it at both ends of the interval bounds it everywhere. Actuator
// speed |q'_j| sdot is bounded by the larger |q'_j| of the two ends times the larger
// sdot of the two ends.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "roadmap/trajectory/timed_path.h"

namespace roadmap {

namespace {

constexpr double kTargetIntervals = 1500;  // grid nodes over the whole path, shared by length
constexpr int kMinLineIntervals = 2, kMinBlendIntervals = 8, kMaxPieceIntervals = 400;
constexpr double kNoLimit = 1e30;

struct Halfplane {
  double a, b, c;  // a x + b u <= c
};

template <int A>
struct Interval {
  const PathPiece<A>* piece;
  double s0, delta;
};

// The constraints on (x, u) at the start node of `iv`, given the largest squared speed
// x_next_max allowed at its end node.
template <int A>
std::vector<Halfplane> intervalConstraints(const Interval<A>& iv, const Actuators<A>& vmax, const Actuators<A>& amax,
                                           double x_next_max) {
  const Actuators<A> tl = iv.piece->tangent(iv.s0), tr = iv.piece->tangent(iv.s0 + iv.delta);
  const Actuators<A>& k = iv.piece->curvature;
  std::vector<Halfplane> h;
  h.reserve(4 * A + 3);
  double x_cap = kNoLimit;
  for (int j = 0; j < A; ++j) {
    double right_b = tr[j] + 2 * iv.delta * k[j];  // q'_R u + q'' (x + 2 delta u)
    h.push_back({k[j], tl[j], amax[j]});
    h.push_back({-k[j], -tl[j], amax[j]});
    h.push_back({k[j], right_b, amax[j]});
    h.push_back({-k[j], -right_b, amax[j]});
    double tangent = std::max(std::abs(tl[j]), std::abs(tr[j]));
    if (tangent > 0) x_cap = std::min(x_cap, vmax[j] * vmax[j] / (tangent * tangent));
  }
  h.push_back({1, 0, x_cap});
  h.push_back({1, 2 * iv.delta, std::min(x_cap, x_next_max)});
  h.push_back({-1, -2 * iv.delta, 0});
  return h;
}

struct URange {
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  double lo_slope = 0, hi_slope = 0;  // d/dx of the active bounds
  bool x_ok = true;                   // constraints without u hold
};

URange admissibleU(const std::vector<Halfplane>& h, double x) {
  URange r;
  for (const Halfplane& p : h) {
    if (p.b == 0) {
      r.x_ok &= p.a * x <= p.c;
      continue;
    }
    double bound = (p.c - p.a * x) / p.b;
    if (p.b > 0 && bound < r.hi) r.hi = bound, r.hi_slope = -p.a / p.b;
    if (p.b < 0 && bound > r.lo) r.lo = bound, r.lo_slope = -p.a / p.b;
  }
  return r;
}

bool feasible(const std::vector<Halfplane>& h, double x) {
  URange r = admissibleU(h, x);
  return r.x_ok && r.lo <= r.hi;
}

// The largest x in [0, cap] with some admissible u. The feasible x form an interval that
// contains 0 (u = 0 is admissible at rest), and hi(x) - lo(x) is concave and piecewise
// linear, so Newton steps from the right reach its last root; bisection backs them up.
double largestFeasibleX(const std::vector<Halfplane>& h, double cap) {
  for (const Halfplane& p : h)
    if (p.b == 0 && p.a > 0) cap = std::min(cap, p.c / p.a);
  double x = cap;
  for (int iter = 0; iter < 100 && x > 0; ++iter) {
    URange r = admissibleU(h, x);
    if (r.x_ok && r.lo <= r.hi) return x;
    double slope = r.hi_slope - r.lo_slope;
    if (!r.x_ok || !(slope < 0)) break;
    double next = x - (r.hi - r.lo) / slope;
    x = next < x ? std::max(0.0, next) : x * (1 - 1e-12);
  }
  double lo = 0, hi = x;
  for (int iter = 0; iter < 200 && hi - lo > 1e-15 * hi; ++iter) {
    double mid = 0.5 * (lo + hi);
    (feasible(h, mid) ? lo : hi) = mid;
  }
  return lo;
}

template <int A>
int intervalsFor(const PathPiece<A>& p, double total_length) {
  double share = std::ceil(kTargetIntervals * p.length / total_length);
  int n = static_cast<int>(std::min<double>(share, kMaxPieceIntervals));
  n = std::max(n, p.corner >= 0 ? kMinBlendIntervals : kMinLineIntervals);
  return n + (n % 2);
}

}  // namespace

template <int A>
TimedPath<A>::TimedPath(BlendedPath<A> path, const Actuators<A>& vmax, const Actuators<A>& amax)
    : path_(std::move(path)) {
  if (path_.pieces.empty()) {
    node_time_ = {0.0};
    return;
  }
  double total = 0;
  for (const PathPiece<A>& p : path_.pieces) total += p.length;
  std::vector<Interval<A>> grid;
  std::vector<bool> stop_at{true};  // per node: the motion is at rest there
  for (size_t k = 0; k < path_.pieces.size(); ++k) {
    const PathPiece<A>& p = path_.pieces[k];
    int n = intervalsFor(p, total);
    for (int i = 0; i < n; ++i) {
      grid.push_back({&p, p.length * i / n, p.length * (i + 1) / n - p.length * i / n});
      stop_at.push_back(i + 1 == n && (k + 1 == path_.pieces.size() || path_.stop_after[k]));
    }
  }
  const size_t m = grid.size();
  std::vector<double> reachable(m + 1, 0.0);  // largest squared speed from which the end is reached
  for (size_t i = m; i-- > 0;)
    reachable[i] =
        stop_at[i] ? 0.0 : largestFeasibleX(intervalConstraints(grid[i], vmax, amax, reachable[i + 1]), kNoLimit);
  std::vector<double> x(m + 1, 0.0);
  for (size_t i = 0; i < m; ++i) {
    URange r = admissibleU(intervalConstraints(grid[i], vmax, amax, reachable[i + 1]), x[i]);
    double next = std::clamp(x[i] + 2 * grid[i].delta * r.hi, 0.0, reachable[i + 1]);
    x[i + 1] = next;
  }
  node_time_.assign(1, 0.0);
  for (size_t i = 0; i < m; ++i) {
    const double v0 = std::sqrt(x[i]), v1 = std::sqrt(x[i + 1]);
    if (!(v0 + v1 > 0)) throw std::logic_error("trajectory: the path speed vanishes on a whole interval");
    node_piece_.push_back(static_cast<int>(grid[i].piece - path_.pieces.data()));
    node_local_s_.push_back(grid[i].s0);
    node_speed_.push_back(v0);
    interval_length_.push_back(grid[i].delta);
    interval_accel_.push_back((x[i + 1] - x[i]) / (2 * grid[i].delta));
    node_time_.push_back(node_time_.back() + 2 * grid[i].delta / (v0 + v1));
  }
}

template <int A>
TimedSample<A> TimedPath<A>::at(double t) const {
  TimedSample<A> out;
  out.t = t;
  if (path_.pieces.empty()) {
    out.lengths.setZero();
    out.velocities.setZero();
    out.accelerations.setZero();
    return out;
  }
  t = std::clamp(t, 0.0, duration());
  size_t i = std::upper_bound(node_time_.begin(), node_time_.end(), t) - node_time_.begin();
  i = std::min(i == 0 ? 0 : i - 1, interval_length_.size() - 1);
  const double tau = t - node_time_[i], u = interval_accel_[i];
  const double ds = std::clamp(node_speed_[i] * tau + 0.5 * u * tau * tau, 0.0, interval_length_[i]);
  const double speed = std::max(0.0, node_speed_[i] + u * tau);
  const PathPiece<A>& p = path_.pieces[node_piece_[i]];
  const double s = node_local_s_[i] + ds;
  out.lengths = p.at(s);
  out.velocities = p.tangent(s) * speed;
  out.accelerations = p.tangent(s) * u + p.curvature * (speed * speed);
  return out;
}

template class TimedPath<3>;
template class TimedPath<6>;
template class TimedPath<9>;
template class TimedPath<12>;
template class TimedPath<15>;

}  // namespace roadmap
