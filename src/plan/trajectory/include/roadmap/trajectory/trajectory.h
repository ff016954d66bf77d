// Timed trajectories through an answer's waypoints (docs/spec.md 10.4): corners blended within a
// tolerance, a time-optimal parameterization along the blended path under per-actuator
// velocity and acceleration limits, samples every dt. Immutable results; thread-safe.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "roadmap/core/deadline.h"
#include "roadmap/model/kinematics.h"
#include "roadmap/motion/motion_check.h"
#include "roadmap/motion/validity.h"

namespace roadmap {

constexpr int kActuators = 9;
// (l1, l2, l3) of section 1, then of sections 2 and 3; l3 = -(l1 + l2) in each.
using ActuatorVector = Eigen::Matrix<double, kActuators, 1>;

ActuatorVector actuatorVector(const ArmLengths& lengths);
// The independent lengths (l1, l2) of each section; l3 is implied.
ArmLengths armLengths(const ActuatorVector& v);

struct TrajectoryLimits {
  ActuatorVector max_velocity = ActuatorVector::Constant(0.01);      // m/s, > 0
  ActuatorVector max_acceleration = ActuatorVector::Constant(0.05);  // m/s^2, > 0
  double dt = 0.01;                                                  // sampling period, s, > 0
  double path_tolerance = 0.0005;                                    // m of actuator length, >= 0
};
// Throws std::invalid_argument naming the bad member.
void validate(const TrajectoryLimits& limits);

struct TrajectorySample {
  double t = 0;
  ActuatorVector lengths, velocities, accelerations;
};

// One piece of the blended path in the nine actuator lengths: q(s) = start + s tangent0
// + s^2 curvature / 2 for s in [0, length]. Lines have zero curvature; a corner blend is
// the parabola that leaves the incoming line tangentially and joins the outgoing one.
struct PathPiece {
  ActuatorVector start, tangent0, curvature;
  double length = 0;
  int corner = -1;  // the waypoint this piece blends, -1 for a line
  ActuatorVector at(double s) const { return start + s * tangent0 + (0.5 * s * s) * curvature; }
  ActuatorVector tangent(double s) const { return tangent0 + s * curvature; }
};

// The geometric path: pieces in order; stop_after[k] when the motion must come to rest
// between piece k and k + 1 (an unblended corner).
struct BlendedPath {
  std::vector<PathPiece> pieces;
  std::vector<bool> stop_after;
};

// Waypoints without repeats (consecutive points closer than 1e-12 m merged), each a
// corner with its own tolerance: corner_tolerance[k] for waypoint k (the first and last
// are ignored: the path starts and ends exactly there). A tolerance of 0 keeps the corner.
BlendedPath blendCorners(const std::vector<ActuatorVector>& waypoints, const std::vector<double>& corner_tolerance);

// A time parameterization s(t) of a BlendedPath on a grid: constant path acceleration
// between grid nodes.
class TimedPath {
 public:
  // Time-optimal (to the grid) parameterization within the limits, at rest at both ends.
  TimedPath(BlendedPath path, const ActuatorVector& max_velocity, const ActuatorVector& max_acceleration);
  double duration() const { return node_time_.empty() ? 0.0 : node_time_.back(); }
  // The motion at time t in [0, duration] (clamped).
  TrajectorySample at(double t) const;
  const BlendedPath& path() const { return path_; }

 private:
  BlendedPath path_;
  std::vector<int> node_piece_;       // piece of the interval starting at node i
  std::vector<double> node_local_s_;  // s within that piece at node i
  std::vector<double> node_time_, node_speed_;
  std::vector<double> interval_length_, interval_accel_;
};

// Lower bound on the duration of any motion at rest at both ends, within the limits,
// that passes within `tolerance` of every waypoint in order (every actuator at once) and
// starts and ends exactly at the first and last. See docs/trajectories.md.
double durationLowerBound(const std::vector<ActuatorVector>& waypoints, const TrajectoryLimits& limits);

// Consecutive waypoints closer than 1e-12 m merged.
std::vector<ActuatorVector> distinctWaypoints(const std::vector<ArmLengths>& waypoints);

// Certified check (docs/spec.md 10.1) of the continuous motion along `path`: lines exactly, each
// blend as chords close enough to it, checked with the arm radius grown by how far the arm
// can move for that deviation. piece_clear[k] for piece k.
// Past the deadline the pieces left are not checked (timed_out; they count as not clear).
struct PathClearance {
  std::vector<bool> piece_clear;
  MotionClearance total;
  bool timed_out = false;
};
PathClearance checkBlendedPath(const BlendedPath& path, const ValidityChecker& validity,
                               Deadline deadline = Deadline());

// A timed motion through `waypoints` (their order; repeats merged) within `limits`, its
// blends shrunk where they would collide: a corner's tolerance is divided by 4 up to three
// times, then the corner is kept (the polyline there, which the planner validated).
struct PlannedMotion {
  TimedPath motion;
  ActuatorVector end;                    // the last waypoint
  double lower_bound = 0;                // durationLowerBound with the requested tolerance
  std::vector<double> corner_tolerance;  // per distinct waypoint, as used
  int corners_reduced = 0;               // corners whose blend was shrunk to clear obstacles
  MotionClearance clearance;             // of the whole motion (clear false: even the polyline collides)
  bool timed_out = false;                // the deadline passed before the motion was certified
};
// If the deadline passes before the blends are certified and the caller gives `polyline`, the certified
// verdict on the waypoints' own motion (a planner's answer has one), the motion stops at every corner
// instead: that motion is the polyline, `polyline` its clearance, and every corner counts as reduced.
// Without `polyline` the result is then timed_out.
// Precondition: validate(limits) passes, waypoints not empty. Deterministic (the deadline aside); thread-safe.
PlannedMotion planMotion(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                         const ValidityChecker& validity, Deadline deadline = Deadline(),
                         const MotionClearance* polyline = nullptr);

// Samples of `motion` every dt from 0, plus the exact end (the last waypoint, at rest).
// Precondition: the result has at most max_points points (see sampleCount).
std::vector<TrajectorySample> sampleMotion(const TimedPath& motion, double dt, const ActuatorVector& end);
size_t sampleCount(double duration, double dt);

}  // namespace roadmap
