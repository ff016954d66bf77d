// Timed trajectories through an answer's waypoints (docs/spec.md 10.4): corners blended within a
// tolerance, a time-optimal parameterization along the blended path under per-actuator
// velocity and acceleration limits, samples every dt. An arm of n sections has 3n actuators;
// the work is done over fixed-size vectors (timed_path.h), chosen once per motion by n.
// Immutable results; thread-safe.
#pragma once

#include <variant>
#include <vector>

#include <Eigen/Core>

#include "roadmap/core/deadline.h"
#include "roadmap/model/kinematics.h"
#include "roadmap/motion/motion_check.h"
#include "roadmap/motion/validity.h"
#include "roadmap/trajectory/timed_path.h"

namespace roadmap {

constexpr int kMaxActuators = 3 * kMaxSections;
// (l1, l2, l3) of section 1, then of the next sections; l3 = -(l1 + l2) in each. 3n entries.
using ActuatorVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxActuators, 1>;

ActuatorVector actuatorVector(const ArmLengths& lengths);
// The independent lengths (l1, l2) of each section; l3 is implied. Precondition: 3n entries.
ArmLengths armLengths(const ActuatorVector& v);

struct TrajectoryLimits {
  // One value for every actuator, or one per actuator (3 per section, the order of ActuatorVector).
  std::vector<double> max_velocity = {0.01};      // m/s, > 0
  std::vector<double> max_acceleration = {0.05};  // m/s^2, > 0
  double dt = 0.01;                               // sampling period, s, > 0
  double path_tolerance = 0.0005;                 // m of actuator length, >= 0
  double velocity(int actuator) const { return max_velocity.size() == 1 ? max_velocity[0] : max_velocity[actuator]; }
  double acceleration(int actuator) const {
    return max_acceleration.size() == 1 ? max_acceleration[0] : max_acceleration[actuator];
  }
  // Both limits give one value or `actuators` values.
  bool fits(int actuators) const;
};
// Throws std::invalid_argument naming the bad member (a limit of neither one nor `actuators` values too).
void validate(const TrajectoryLimits& limits, int actuators);

struct TrajectorySample {
  double t = 0;
  ActuatorVector lengths, velocities, accelerations;
};

// A TimedPath of any arm.
class TimedMotion {
 public:
  template <int A>
  explicit TimedMotion(TimedPath<A> path) : path_(std::move(path)) {}
  int actuators() const;
  double duration() const;
  // The motion at time t in [0, duration] (clamped).
  TrajectorySample at(double t) const;
  // The path of an arm of A actuators; nullptr for another arm.
  template <int A>
  const TimedPath<A>* get() const {
    return std::get_if<TimedPath<A>>(&path_);
  }

 private:
  std::variant<TimedPath<3>, TimedPath<6>, TimedPath<9>, TimedPath<12>, TimedPath<15>> path_;
};

// Lower bound on the duration of any motion at rest at both ends, within the limits,
// that passes within `tolerance` of every waypoint in order (every actuator at once) and
// starts and ends exactly at the first and last. See docs/trajectories.md.
// Precondition: the limits fit the waypoints' actuators.
double durationLowerBound(const std::vector<ActuatorVector>& waypoints, const TrajectoryLimits& limits);

// Consecutive waypoints closer than 1e-12 m merged.
std::vector<ActuatorVector> distinctWaypoints(const std::vector<ArmLengths>& waypoints);

// A timed motion through `waypoints` (their order; repeats merged) within `limits`, its
// blends shrunk where they would collide: a corner's tolerance is divided by 4 up to three
// times, then the corner is kept (the polyline there, which the planner validated).
struct PlannedMotion {
  TimedMotion motion;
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
// Precondition: validate(limits, 3 n) passes for the checker's robot of n sections, waypoints not empty,
// each of n sections. Deterministic (the deadline aside); thread-safe.
PlannedMotion planMotion(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                         const ValidityChecker& validity, Deadline deadline = Deadline(),
                         const MotionClearance* polyline = nullptr);

// Samples of `motion` every dt from 0, plus the exact end (the last waypoint, at rest).
// Precondition: the result has at most max_points points (see sampleCount).
std::vector<TrajectorySample> sampleMotion(const TimedMotion& motion, double dt, const ActuatorVector& end);
size_t sampleCount(double duration, double dt);

}  // namespace roadmap
