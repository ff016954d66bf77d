// Corner blending of the waypoint polyline (docs/spec.md 10.4).
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "roadmap/trajectory/timed_path.h"

namespace roadmap {

namespace {

constexpr double kSameDirection = 1e-12;  // max |u_out - u_in| below which a corner is no corner

template <int A>
PathPiece<A> linePiece(const Actuators<A>& from, const Actuators<A>& to) {
  PathPiece<A> p;
  p.start = from;
  p.length = (to - from).norm();
  p.tangent0 = (to - from) / p.length;
  p.curvature.setZero();
  return p;
}

// The parabola from w - d u_in to w + d u_out, tangent to both lines; at its middle it
// passes d |u_out - u_in| / 4 from w, per actuator.
template <int A>
PathPiece<A> blendPiece(const Actuators<A>& w, const Actuators<A>& u_in, const Actuators<A>& u_out, double d,
                        int corner) {
  PathPiece<A> p;
  p.start = w - d * u_in;
  p.tangent0 = u_in;
  p.length = 2 * d;
  p.curvature = (u_out - u_in) / p.length;
  p.corner = corner;
  return p;
}

}  // namespace

template <int A>
BlendedPath<A> blendCorners(const std::vector<Actuators<A>>& w, const std::vector<double>& corner_tolerance) {
  if (corner_tolerance.size() != w.size()) throw std::invalid_argument("one corner tolerance per waypoint");
  BlendedPath<A> path;
  const size_t n = w.size();
  if (n < 2) return path;
  std::vector<Actuators<A>> dir(n - 1);
  std::vector<double> seg(n - 1), blend(n, 0.0);
  for (size_t k = 0; k + 1 < n; ++k) {
    seg[k] = (w[k + 1] - w[k]).norm();
    if (!(seg[k] > 0))
      throw std::invalid_argument("waypoints " + std::to_string(k) + " and " + std::to_string(k + 1) + " coincide");
    dir[k] = (w[k + 1] - w[k]) / seg[k];
  }
  // The blend each corner wants (tolerance-limited), then each segment shared between its
  // two corners in proportion; a segment that ends at the start, the end or a kept corner
  // keeps a tenth as a line (the motion starts, ends or stops on it).
  std::vector<bool> sharp(n, false);
  std::vector<double> want(n, 0.0);
  for (size_t k = 1; k + 1 < n; ++k) {
    double turn = (dir[k] - dir[k - 1]).cwiseAbs().maxCoeff();
    if (turn < kSameDirection) continue;
    if (!(corner_tolerance[k] > 0))
      sharp[k] = true;
    else
      want[k] = 4 * corner_tolerance[k] / turn;
  }
  auto share = [&](size_t corner, size_t segment) {
    size_t other = segment == corner ? segment + 1 : segment;
    double usable = (other == 0 || other + 1 == n || sharp[other]) ? 0.9 * seg[segment] : seg[segment];
    return want[corner] + want[other] > usable ? usable * want[corner] / (want[corner] + want[other]) : want[corner];
  };
  for (size_t k = 1; k + 1 < n; ++k) blend[k] = std::min(share(k, k - 1), share(k, k));
  for (size_t k = 0; k + 1 < n; ++k) {
    Actuators<A> from = w[k] + blend[k] * dir[k], to = w[k + 1] - blend[k + 1] * dir[k];
    if (seg[k] - blend[k] - blend[k + 1] > 1e-9 * seg[k]) {
      path.pieces.push_back(linePiece(from, to));
      path.stop_after.push_back(sharp[k + 1]);
    }
    if (k + 2 < n && blend[k + 1] > 0) {
      path.pieces.push_back(blendPiece(w[k + 1], dir[k], dir[k + 1], blend[k + 1], static_cast<int>(k + 1)));
      path.stop_after.push_back(false);
    }
  }
  return path;
}

template BlendedPath<3> blendCorners<3>(const std::vector<Actuators<3>>&, const std::vector<double>&);
template BlendedPath<6> blendCorners<6>(const std::vector<Actuators<6>>&, const std::vector<double>&);
template BlendedPath<9> blendCorners<9>(const std::vector<Actuators<9>>&, const std::vector<double>&);
template BlendedPath<12> blendCorners<12>(const std::vector<Actuators<12>>&, const std::vector<double>&);
template BlendedPath<15> blendCorners<15>(const std::vector<Actuators<15>>&, const std::vector<double>&);

}  // namespace roadmap
