// Trajectory helpers: actuator vectors, limits, the duration lower bound, sampling.
#include "roadmap/trajectory/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace roadmap {

ActuatorVector actuatorVector(const ArmLengths& lengths) {
  ActuatorVector v;
  for (int i = 0; i < kSections; ++i) {
    v[3 * i] = lengths[i][0];
    v[3 * i + 1] = lengths[i][1];
    v[3 * i + 2] = -(lengths[i][0] + lengths[i][1]);
  }
  return v;
}

ArmLengths armLengths(const ActuatorVector& v) {
  ArmLengths l;
  for (int i = 0; i < kSections; ++i) l[i] = {v[3 * i], v[3 * i + 1]};
  return l;
}

void validate(const TrajectoryLimits& limits) {
  for (int j = 0; j < kActuators; ++j) {
    if (!(std::isfinite(limits.max_velocity[j]) && limits.max_velocity[j] > 0))
      throw std::invalid_argument("max_velocity[" + std::to_string(j) + "] must be a finite number > 0");
    if (!(std::isfinite(limits.max_acceleration[j]) && limits.max_acceleration[j] > 0))
      throw std::invalid_argument("max_acceleration[" + std::to_string(j) + "] must be a finite number > 0");
  }
  if (!(std::isfinite(limits.dt) && limits.dt > 0)) throw std::invalid_argument("dt must be a finite number > 0");
  if (!(std::isfinite(limits.path_tolerance) && limits.path_tolerance >= 0))
    throw std::invalid_argument("path_tolerance must be a finite number >= 0");
}

std::vector<ActuatorVector> distinctWaypoints(const std::vector<ArmLengths>& waypoints) {
  std::vector<ActuatorVector> out;
  for (const ArmLengths& l : waypoints) {
    ActuatorVector v = actuatorVector(l);
    if (out.empty() || (v - out.back()).norm() > 1e-12) out.push_back(v);
  }
  return out;
}

namespace {

// Shortest time to move d from rest to rest with |v| <= vmax, |a| <= amax.
double restToRestTime(double d, double vmax, double amax) {
  if (!(d > 0)) return 0;
  return d >= vmax * vmax / amax ? d / vmax + vmax / amax : 2 * std::sqrt(d / amax);
}

// The runs of the tautest sequence y_0 .. y_n with y_0 = x_0, y_n = x_n, |y_k - x_k| <= e in
// between: [lo, hi] are the positions still open since the last forced move; a move forced
// against the current direction turns at the end of [lo, hi] nearest to where it goes.
std::vector<double> forcedRuns(const std::vector<double>& x, double e) {
  std::vector<double> runs;
  double lo = x.front(), hi = x.front(), turn = x.front();
  int dir = 0;
  for (size_t k = 1; k < x.size(); ++k) {
    const double tol = k + 1 == x.size() ? 0.0 : e, a = x[k] - tol, b = x[k] + tol;
    if (b < lo) {
      if (dir > 0) runs.push_back(lo - turn), turn = lo;
      lo = hi = b, dir = -1;
    } else if (a > hi) {
      if (dir < 0) runs.push_back(turn - hi), turn = hi;
      lo = hi = a, dir = 1;
    } else {
      lo = std::max(lo, a), hi = std::min(hi, b);
    }
  }
  runs.push_back(std::abs(x.back() - turn));
  return runs;
}

}  // namespace

// Two bounds, the larger wins. (1) Between passing waypoints k and k+1 actuator j moves at
// least |w_k+1 - w_k| - 2e (no slack at the exact ends), at most at its velocity limit.
// (2) Where the waypoints force actuator j to turn (up by more than 2e, then down by more
// than 2e), any motion has a local extremum, at rest, beyond the turning value of the
// tautest sequence; between consecutive ones it moves rest to rest at least that run, which
// takes at least the bang-bang time of the run.
double durationLowerBound(const std::vector<ActuatorVector>& w, const TrajectoryLimits& limits) {
  if (w.size() < 2) return 0;
  const double e = limits.path_tolerance;
  double by_segments = 0;
  for (size_t k = 0; k + 1 < w.size(); ++k) {
    double slack = (k == 0 ? 0.0 : e) + (k + 2 == w.size() ? 0.0 : e), worst = 0;
    for (int j = 0; j < kActuators; ++j)
      worst = std::max(worst, std::max(0.0, std::abs(w[k + 1][j] - w[k][j]) - slack) / limits.max_velocity[j]);
    by_segments += worst;
  }
  double by_actuator = 0;
  for (int j = 0; j < kActuators; ++j) {
    std::vector<double> x;
    for (const ActuatorVector& p : w) x.push_back(p[j]);
    double t = 0;
    for (double run : forcedRuns(x, e)) t += restToRestTime(run, limits.max_velocity[j], limits.max_acceleration[j]);
    by_actuator = std::max(by_actuator, t);
  }
  return std::max(by_segments, by_actuator);
}

size_t sampleCount(double duration, double dt) {
  if (!(duration > 0)) return 1;
  double regular = std::floor((duration - 1e-9 * dt) / dt) + 1;
  if (!(regular < 1e15)) return std::numeric_limits<size_t>::max();
  return static_cast<size_t>(regular) + 1;
}

namespace {
// l3 = -(l1 + l2) exactly, in every section.
void closeSections(ActuatorVector& v) {
  for (int i = 0; i < kSections; ++i) v[3 * i + 2] = -(v[3 * i] + v[3 * i + 1]);
}
}  // namespace

std::vector<TrajectorySample> sampleMotion(const TimedPath& motion, double dt, const ActuatorVector& end) {
  const size_t n = sampleCount(motion.duration(), dt);
  std::vector<TrajectorySample> out;
  out.reserve(n);
  for (size_t k = 0; k + 1 < n; ++k) {
    TrajectorySample s = motion.at(static_cast<double>(k) * dt);
    closeSections(s.lengths);
    closeSections(s.velocities);
    closeSections(s.accelerations);
    out.push_back(s);
  }
  TrajectorySample last;
  last.t = motion.duration();
  last.lengths = end;
  closeSections(last.lengths);
  last.velocities.setZero();
  last.accelerations.setZero();
  out.push_back(last);
  return out;
}

}  // namespace roadmap
