// The trajectory room's algorithms over a fixed number A of actuators, three per section
// (docs/spec.md 10.4): fixed-size vectors, so that each arm's arithmetic (Eigen's reductions
// included) is the same wherever it runs. Defined for A = 3, 6, ..., 3 kMaxSections only.
// Immutable results; thread-safe.
#pragma once

#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "roadmap/core/deadline.h"
#include "roadmap/model/kinematics.h"
#include "roadmap/motion/motion_check.h"
#include "roadmap/motion/validity.h"

namespace roadmap {

// (l1, l2, l3) of section 1, then of the next sections; l3 = -(l1 + l2) in each.
template <int A>
using Actuators = Eigen::Matrix<double, A, 1>;

// Calls f(std::integral_constant<int, A>()) with A = actuators; throws std::invalid_argument for a
// count that is not 3 per section of 1 to kMaxSections sections.
template <class F>
decltype(auto) withActuatorCount(int actuators, F&& f) {
  if (actuators % 3 != 0 || actuators < 3 || actuators > 3 * kMaxSections)
    throw std::invalid_argument("trajectory: " + std::to_string(actuators) +
                                " actuators, not 3 per section of 1 to 5 sections");
  return withSectionCount(actuators / 3,
                          [&](auto n) { return f(std::integral_constant<int, 3 * decltype(n)::value>{}); });
}

template <int A>
Actuators<A> fixedActuators(const ArmLengths& lengths);
template <int A>
ArmLengths fixedArmLengths(const Actuators<A>& v);

// One piece of the blended path in the actuator lengths: q(s) = start + s tangent0
// + s^2 curvature / 2 for s in [0, length]. Lines have zero curvature; a corner blend is
// the parabola that leaves the incoming line tangentially and joins the outgoing one.
template <int A>
struct PathPiece {
  Actuators<A> start, tangent0, curvature;
  double length = 0;
  int corner = -1;  // the waypoint this piece blends, -1 for a line
  Actuators<A> at(double s) const { return start + s * tangent0 + (0.5 * s * s) * curvature; }
  Actuators<A> tangent(double s) const { return tangent0 + s * curvature; }
};

// The geometric path: pieces in order; stop_after[k] when the motion must come to rest
// between piece k and k + 1 (an unblended corner).
template <int A>
struct BlendedPath {
  std::vector<PathPiece<A>> pieces;
  std::vector<bool> stop_after;
};

// Waypoints without repeats (consecutive points closer than 1e-12 m merged), each a
// corner with its own tolerance: corner_tolerance[k] for waypoint k (the first and last
// are ignored: the path starts and ends exactly there). A tolerance of 0 keeps the corner.
template <int A>
BlendedPath<A> blendCorners(const std::vector<Actuators<A>>& waypoints, const std::vector<double>& corner_tolerance);

template <int A>
struct TimedSample {
  double t = 0;
  Actuators<A> lengths, velocities, accelerations;
};

// A time parameterization s(t) of a BlendedPath on a grid: constant path acceleration
// between grid nodes.
template <int A>
class TimedPath {
 public:
  static constexpr int kActuators = A;
  // Time-optimal (to the grid) parameterization within the limits, at rest at both ends.
  TimedPath(BlendedPath<A> path, const Actuators<A>& max_velocity, const Actuators<A>& max_acceleration);
  double duration() const { return node_time_.empty() ? 0.0 : node_time_.back(); }
  // The motion at time t in [0, duration] (clamped).
  TimedSample<A> at(double t) const;
  const BlendedPath<A>& path() const { return path_; }

 private:
  BlendedPath<A> path_;
  std::vector<int> node_piece_;       // piece of the interval starting at node i
  std::vector<double> node_local_s_;  // s within that piece at node i
  std::vector<double> node_time_, node_speed_;
  std::vector<double> interval_length_, interval_accel_;
};

// Consecutive waypoints closer than 1e-12 m merged.
template <int A>
std::vector<Actuators<A>> fixedDistinctWaypoints(const std::vector<ArmLengths>& waypoints);

// Certified check (docs/spec.md 10.1) of the continuous motion along `path`: lines exactly, each
// blend as chords close enough to it, checked with the arm radius grown by how far the arm
// can move for that deviation. piece_clear[k] for piece k.
// Past the deadline the pieces left are not checked (timed_out; they count as not clear).
struct PathClearance {
  std::vector<bool> piece_clear;
  MotionClearance total;
  bool timed_out = false;
};
// Precondition: the validity checker's robot has A / 3 sections.
template <int A>
PathClearance checkBlendedPath(const BlendedPath<A>& path, const ValidityChecker& validity,
                               Deadline deadline = Deadline());

}  // namespace roadmap
