// Trajectory helpers: actuator vectors, limits, the duration lower bound, sampling.
#include "roadmap/trajectory/trajectory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace roadmap {

template <int A>
Actuators<A> fixedActuators(const ArmLengths& lengths) {
  Actuators<A> v;
  for (int i = 0; i < A / 3; ++i) {
    v[3 * i] = lengths[i][0];
    v[3 * i + 1] = lengths[i][1];
    v[3 * i + 2] = -(lengths[i][0] + lengths[i][1]);
  }
  return v;
}

template <int A>
ArmLengths fixedArmLengths(const Actuators<A>& v) {
  ArmLengths l(A / 3);
  for (int i = 0; i < A / 3; ++i) l[i] = {v[3 * i], v[3 * i + 1]};
  return l;
}

template <int A>
std::vector<Actuators<A>> fixedDistinctWaypoints(const std::vector<ArmLengths>& waypoints) {
  std::vector<Actuators<A>> out;
  for (const ArmLengths& l : waypoints) {
    Actuators<A> v = fixedActuators<A>(l);
    if (out.empty() || (v - out.back()).norm() > 1e-12) out.push_back(v);
  }
  return out;
}

#define ROADMAP_ACTUATOR_HELPERS(A)                            \
  template Actuators<A> fixedActuators<A>(const ArmLengths&);  \
  template ArmLengths fixedArmLengths<A>(const Actuators<A>&); \
  template std::vector<Actuators<(A)>> fixedDistinctWaypoints<A>(const std::vector<ArmLengths>&);
ROADMAP_ACTUATOR_HELPERS(3)
ROADMAP_ACTUATOR_HELPERS(6)
ROADMAP_ACTUATOR_HELPERS(9)
ROADMAP_ACTUATOR_HELPERS(12)
ROADMAP_ACTUATOR_HELPERS(15)
#undef ROADMAP_ACTUATOR_HELPERS

ActuatorVector actuatorVector(const ArmLengths& lengths) {
  ActuatorVector v(3 * lengths.size());
  for (int i = 0; i < lengths.size(); ++i) {
    v[3 * i] = lengths[i][0];
    v[3 * i + 1] = lengths[i][1];
    v[3 * i + 2] = -(lengths[i][0] + lengths[i][1]);
  }
  return v;
}

ArmLengths armLengths(const ActuatorVector& v) {
  ArmLengths l(static_cast<int>(v.size() / 3));
  for (int i = 0; i < l.size(); ++i) l[i] = {v[3 * i], v[3 * i + 1]};
  return l;
}

bool TrajectoryLimits::fits(int actuators) const {
  auto one = [&](const std::vector<double>& v) { return v.size() == 1 || v.size() == static_cast<size_t>(actuators); };
  return one(max_velocity) && one(max_acceleration);
}

void validate(const TrajectoryLimits& limits, int actuators) {
  auto check = [&](const std::vector<double>& v, const char* name) {
    if (v.size() != 1 && v.size() != static_cast<size_t>(actuators))
      throw std::invalid_argument(std::string(name) + " must hold 1 or " + std::to_string(actuators) + " values, not " +
                                  std::to_string(v.size()));
    for (size_t j = 0; j < v.size(); ++j)
      if (!(std::isfinite(v[j]) && v[j] > 0))
        throw std::invalid_argument(std::string(name) + "[" + std::to_string(j) + "] must be a finite number > 0");
  };
  check(limits.max_velocity, "max_velocity");
  check(limits.max_acceleration, "max_acceleration");
  if (!(std::isfinite(limits.dt) && limits.dt > 0)) throw std::invalid_argument("dt must be a finite number > 0");
  if (!(std::isfinite(limits.path_tolerance) && limits.path_tolerance >= 0))
    throw std::invalid_argument("path_tolerance must be a finite number >= 0");
}

std::vector<ActuatorVector> distinctWaypoints(const std::vector<ArmLengths>& waypoints) {
  if (waypoints.empty()) return {};
  return withActuatorCount(3 * waypoints.front().size(), [&](auto a) {
    std::vector<ActuatorVector> out;
    for (const auto& v : fixedDistinctWaypoints<decltype(a)::value>(waypoints)) out.push_back(v);
    return out;
  });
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
// takes at least the bang-bang time of the run. Scalar arithmetic only: the same for any vector type.
double durationLowerBound(const std::vector<ActuatorVector>& w, const TrajectoryLimits& limits) {
  if (w.size() < 2) return 0;
  const int actuators = static_cast<int>(w.front().size());
  const double e = limits.path_tolerance;
  double by_segments = 0;
  for (size_t k = 0; k + 1 < w.size(); ++k) {
    double slack = (k == 0 ? 0.0 : e) + (k + 2 == w.size() ? 0.0 : e), worst = 0;
    for (int j = 0; j < actuators; ++j)
      worst = std::max(worst, std::max(0.0, std::abs(w[k + 1][j] - w[k][j]) - slack) / limits.velocity(j));
    by_segments += worst;
  }
  double by_actuator = 0;
  for (int j = 0; j < actuators; ++j) {
    std::vector<double> x;
    for (const ActuatorVector& p : w) x.push_back(p[j]);
    double t = 0;
    for (double run : forcedRuns(x, e)) t += restToRestTime(run, limits.velocity(j), limits.acceleration(j));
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
template <int A>
void closeSections(Actuators<A>& v) {
  for (int i = 0; i < A / 3; ++i) v[3 * i + 2] = -(v[3 * i] + v[3 * i + 1]);
}

template <int A>
TrajectorySample dynamicSample(const TimedSample<A>& s) {
  return {s.t, s.lengths, s.velocities, s.accelerations};
}

template <int A>
std::vector<TrajectorySample> samplePath(const TimedPath<A>& motion, double dt, const Actuators<A>& end) {
  const size_t n = sampleCount(motion.duration(), dt);
  std::vector<TrajectorySample> out;
  out.reserve(n);
  for (size_t k = 0; k + 1 < n; ++k) {
    TimedSample<A> s = motion.at(static_cast<double>(k) * dt);
    closeSections<A>(s.lengths);
    closeSections<A>(s.velocities);
    closeSections<A>(s.accelerations);
    out.push_back(dynamicSample(s));
  }
  TimedSample<A> last;
  last.t = motion.duration();
  last.lengths = end;
  closeSections<A>(last.lengths);
  last.velocities.setZero();
  last.accelerations.setZero();
  out.push_back(dynamicSample(last));
  return out;
}

}  // namespace

int TimedMotion::actuators() const {
  return std::visit([](const auto& p) { return std::decay_t<decltype(p)>::kActuators; }, path_);
}

double TimedMotion::duration() const {
  return std::visit([](const auto& p) { return p.duration(); }, path_);
}

TrajectorySample TimedMotion::at(double t) const {
  return std::visit([&](const auto& p) { return dynamicSample(p.at(t)); }, path_);
}

std::vector<TrajectorySample> sampleMotion(const TimedMotion& motion, double dt, const ActuatorVector& end) {
  return withActuatorCount(motion.actuators(), [&](auto a) {
    constexpr int A = decltype(a)::value;
    const TimedPath<A>& path = *motion.get<A>();
    if (end.size() != A) throw std::invalid_argument("sampleMotion: the end has another arm's actuators");
    return samplePath<A>(path, dt, Actuators<A>(end));
  });
}

}  // namespace roadmap
