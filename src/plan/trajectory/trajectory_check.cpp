// Collision validation of blended motions, and blends shrunk until they clear.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "roadmap/trajectory/trajectory.h"

namespace roadmap {

namespace {

constexpr double kChordDeviation = 2e-6;  // m of actuator length between a blend and its chords
constexpr int kShrinkSteps = 3;           // tolerance / 4 per step, then 0
constexpr double kShrinkFactor = 0.25;

// How far any point of the arm can move when every actuator length changes by at most
// `deviation`: the speed bound of the motion of that size in the worst direction (l1 and l2
// opposite, the largest bending change with |l3| <= deviation too).
double armDisplacementBound(double deviation, const RobotDescription& robot) {
  const int n = robot.sectionCount();
  const ArmLengths zero(n, SectionLengths{0, 0}), worst(n, SectionLengths{deviation, -deviation});
  MotionSpeedBound b = motionSpeedBound(zero, worst, robot);
  double m = 0;
  for (int j = 0; j < n; ++j) m = std::max({m, b.arc[j], b.joint[j]});
  return m;
}

void merge(MotionClearance& total, const MotionClearance& part) {
  total.clear = total.clear && part.clear;
  total.timed_out = total.timed_out || part.timed_out;
  total.min_clearance = std::min(total.min_clearance, part.min_clearance);
  total.evaluations += part.evaluations;
}

template <int A>
MotionClearance checkPiece(const PathPiece<A>& p, const ValidityChecker& validity, const Deadline& deadline) {
  const RobotDescription& robot = validity.robot();
  const ObstacleList& obstacles = validity.obstacles();
  const double arm_radius = validity.armRadius();
  if (p.corner < 0)
    return certifyMotion(fixedArmLengths<A>(p.at(0)), fixedArmLengths<A>(p.at(p.length)), robot, obstacles, arm_radius,
                         deadline);
  // A chord of length h deviates from the parabola by |q''| h^2 / 8.
  const double bend = p.curvature.cwiseAbs().maxCoeff();
  const int chords = std::max(1, static_cast<int>(std::ceil(p.length * std::sqrt(bend / (8 * kChordDeviation)))));
  const double h = p.length / chords;
  const double grow = armDisplacementBound(bend * h * h / 8, robot);
  MotionClearance total;
  for (int i = 0; i < chords && total.clear; ++i)
    merge(total, certifyMotion(fixedArmLengths<A>(p.at(i * h)),
                               fixedArmLengths<A>(p.at(i + 1 == chords ? p.length : (i + 1) * h)), robot, obstacles,
                               arm_radius + grow, deadline));
  return total;
}

}  // namespace

template <int A>
PathClearance checkBlendedPath(const BlendedPath<A>& path, const ValidityChecker& validity, Deadline deadline) {
  PathClearance out;
  const Deadline both = deadline.min(validity.deadline());
  for (const PathPiece<A>& p : path.pieces) {
    MotionClearance c;
    if (validity.hasObstacles()) {
      if (both.expired())
        c.timed_out = true;
      else
        c = checkPiece(p, validity, both);
    }
    if (c.timed_out) {  // this piece and the rest unchecked: not certified
      out.timed_out = true;
      out.total.clear = false;
      out.piece_clear.resize(path.pieces.size(), false);
      break;
    }
    out.piece_clear.push_back(c.clear);
    merge(out.total, c);
  }
  return out;
}

template PathClearance checkBlendedPath<3>(const BlendedPath<3>&, const ValidityChecker&, Deadline);
template PathClearance checkBlendedPath<6>(const BlendedPath<6>&, const ValidityChecker&, Deadline);
template PathClearance checkBlendedPath<9>(const BlendedPath<9>&, const ValidityChecker&, Deadline);
template PathClearance checkBlendedPath<12>(const BlendedPath<12>&, const ValidityChecker&, Deadline);
template PathClearance checkBlendedPath<15>(const BlendedPath<15>&, const ValidityChecker&, Deadline);

namespace {

template <int A>
PlannedMotion planFixed(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                        const ValidityChecker& validity, Deadline deadline, const MotionClearance* polyline) {
  std::vector<Actuators<A>> w = fixedDistinctWaypoints<A>(waypoints);
  std::vector<double> tolerance(w.size(), limits.path_tolerance);
  std::vector<int> shrunk(w.size(), 0);
  BlendedPath<A> path = blendCorners<A>(w, tolerance);
  PathClearance check = checkBlendedPath(path, validity, deadline);
  for (int round = 0; round <= kShrinkSteps && !check.total.clear && !check.timed_out; ++round) {
    bool changed = false;
    for (size_t k = 0; k < path.pieces.size(); ++k) {
      int corner = path.pieces[k].corner;
      if (check.piece_clear[k] || corner < 0) continue;
      tolerance[corner] = ++shrunk[corner] > kShrinkSteps ? 0.0 : tolerance[corner] * kShrinkFactor;
      changed = true;
    }
    if (!changed) break;  // a line collides: the polyline itself is not clear
    path = blendCorners(w, tolerance);
    check = checkBlendedPath(path, validity, deadline);
  }
  if (check.timed_out && polyline) {  // out of time: stop at every corner, on the motion already certified
    for (size_t k = 1; k + 1 < w.size(); ++k)
      if (tolerance[k] > 0) {
        tolerance[k] = 0;
        shrunk[k] = kShrinkSteps + 1;
      }
    path = blendCorners(w, tolerance);
    check = PathClearance{std::vector<bool>(path.pieces.size(), polyline->clear), *polyline, false};
  }
  Actuators<A> vmax, amax;
  for (int j = 0; j < A; ++j) vmax[j] = limits.velocity(j), amax[j] = limits.acceleration(j);
  const std::vector<ActuatorVector> distinct(w.begin(), w.end());
  PlannedMotion out{TimedMotion(TimedPath<A>(path, vmax, amax)),
                    w.back(),
                    durationLowerBound(distinct, limits),
                    tolerance,
                    0,
                    check.total,
                    check.timed_out};
  out.corners_reduced = static_cast<int>(std::count_if(shrunk.begin(), shrunk.end(), [](int s) { return s > 0; }));
  return out;
}

}  // namespace

PlannedMotion planMotion(const std::vector<ArmLengths>& waypoints, const TrajectoryLimits& limits,
                         const ValidityChecker& validity, Deadline deadline, const MotionClearance* polyline) {
  const int sections = validity.robot().sectionCount();
  validate(limits, 3 * sections);
  for (const ArmLengths& l : waypoints)
    if (l.size() != sections) throw std::invalid_argument("planMotion: a waypoint of another arm's sections");
  return withActuatorCount(3 * sections, [&](auto a) {
    return planFixed<decltype(a)::value>(waypoints, limits, validity, deadline, polyline);
  });
}

}  // namespace roadmap
