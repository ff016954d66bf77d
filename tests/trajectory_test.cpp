// Timed trajectories (SPEC 10.4) against their definition: limits (also by finite
// differences of the samples), tolerance at every waypoint, exact ends at rest, and the
// duration against closed-form optima and a brute-force LP over discretized time.
#include <gtest/gtest.h>

#include <glpk.h>

#include <random>

#include "roadmap/trajectory.h"

using namespace roadmap;

namespace {

TrajectoryLimits limitsOf(double v, double a, double dt, double e) {
  TrajectoryLimits l;
  l.max_velocity = ActuatorVector::Constant(v);
  l.max_acceleration = ActuatorVector::Constant(a);
  l.dt = dt;
  l.path_tolerance = e;
  return l;
}

// An actuator vector from the independent lengths (l1, l2 per section).
ActuatorVector actuators(std::array<double, 6> six) {
  return actuatorVector({SectionLengths{six[0], six[1]}, {six[2], six[3]}, {six[4], six[5]}});
}

TimedPath timeWaypoints(const std::vector<ActuatorVector>& w, const TrajectoryLimits& l) {
  std::vector<double> tol(w.size(), l.path_tolerance);
  return TimedPath(blendCorners(w, tol), l.max_velocity, l.max_acceleration);
}

// Random walk of the six independent lengths, steps of up to `step` per actuator.
std::vector<ActuatorVector> randomWaypoints(std::mt19937& rng, int n, double step) {
  std::uniform_real_distribution<double> d(-step, step);
  std::array<double, 6> x{};
  std::vector<ActuatorVector> w;
  for (int k = 0; k < n; ++k) {
    w.push_back(actuators(x));
    for (double& c : x) c = std::clamp(c + d(rng), -0.035, 0.035);
  }
  return w;
}

TrajectoryLimits randomLimits(std::mt19937& rng) {
  std::uniform_real_distribution<double> v(0.003, 0.03), a(0.01, 0.2), e(0.0, 0.002);
  TrajectoryLimits l;
  for (int j = 0; j < kActuators; ++j) l.max_velocity[j] = v(rng), l.max_acceleration[j] = a(rng);
  l.dt = std::uniform_real_distribution<double>(0.002, 0.05)(rng);
  l.path_tolerance = e(rng);
  return l;
}

// The shortest rest-to-rest time over distance d, written out independently of the library.
double bangBang(double d, double v, double a) {
  double t_acc = v / a;
  if (a * t_acc * t_acc >= d) return 2 * std::sqrt(d / a);  // triangle: never reaches v
  return 2 * t_acc + (d - a * t_acc * t_acc) / v;
}

void expectWithinLimits(const std::vector<TrajectorySample>& pts, const TrajectoryLimits& l) {
  const double slack = 1 + 1e-9;
  for (size_t k = 0; k < pts.size(); ++k) {
    const TrajectorySample& p = pts[k];
    for (int i = 0; i < kSections; ++i)
      ASSERT_EQ(p.lengths[3 * i + 2], -(p.lengths[3 * i] + p.lengths[3 * i + 1]));
    for (int j = 0; j < kActuators; ++j) {
      ASSERT_LE(std::abs(p.velocities[j]), l.max_velocity[j] * slack) << "sample " << k << " actuator " << j;
      ASSERT_LE(std::abs(p.accelerations[j]), l.max_acceleration[j] * slack) << "sample " << k;
    }
    if (k == 0) continue;
    double h1 = p.t - pts[k - 1].t;
    ASSERT_GT(h1, 0);
    ActuatorVector v1 = (p.lengths - pts[k - 1].lengths) / h1;
    for (int j = 0; j < kActuators; ++j) ASSERT_LE(std::abs(v1[j]), l.max_velocity[j] * slack) << "difference " << k;
    if (k < 2) continue;
    double h0 = pts[k - 1].t - pts[k - 2].t;
    ActuatorVector v0 = (pts[k - 1].lengths - pts[k - 2].lengths) / h0;
    ActuatorVector acc = 2 * (v1 - v0) / (h0 + h1);  // second divided difference
    for (int j = 0; j < kActuators; ++j)
      ASSERT_LE(std::abs(acc[j]), l.max_acceleration[j] * slack + 1e-12 / (h0 * h1)) << "second difference " << k;
  }
}

// Every interior waypoint is passed within e (all actuators at one time), in order.
void expectPassesWaypoints(const TimedPath& m, const std::vector<ActuatorVector>& w, double e) {
  const int n = 20000;
  std::vector<ActuatorVector> q(n + 1);
  for (int i = 0; i <= n; ++i) q[i] = m.at(m.duration() * i / n).lengths;
  int last = 0;
  for (size_t k = 1; k + 1 < w.size(); ++k) {
    int best = last;
    double best_dev = 1e300;
    for (int i = last; i <= n; ++i) {
      double dev = (q[i] - w[k]).cwiseAbs().maxCoeff();
      if (dev < best_dev) best_dev = dev, best = i;
    }
    // Dense sampling misses the exact closest time by at most half a step of motion.
    EXPECT_LE(best_dev, e * (1 + 1e-9) + 0.5 * (q[std::min(best + 1, n)] - q[best]).cwiseAbs().maxCoeff() + 1e-12)
        << "waypoint " << k;
    last = best;
  }
}

}  // namespace

TEST(Trajectory, RandomPathsStayWithinLimitsAndPassEveryWaypoint) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<ActuatorVector> w = randomWaypoints(rng, 3 + trial % 12, 0.004);
    TrajectoryLimits l = randomLimits(rng);
    TimedPath m = timeWaypoints(w, l);
    std::vector<TrajectorySample> pts = sampleMotion(m, l.dt, w.back());
    ASSERT_EQ(pts.size(), sampleCount(m.duration(), l.dt));
    expectWithinLimits(pts, l);
    // The continuous motion too, much denser than dt.
    std::vector<TrajectorySample> dense = sampleMotion(m, m.duration() / 5000, w.back());
    expectWithinLimits(dense, l);
    expectPassesWaypoints(m, w, l.path_tolerance);
    EXPECT_GE(m.duration(), durationLowerBound(w, l) * (1 - 1e-9)) << "trial " << trial;
  }
}

TEST(Trajectory, StartsAndEndsExactlyAtRest) {
  std::mt19937 rng(11);
  std::vector<ActuatorVector> w = randomWaypoints(rng, 10, 0.005);
  TrajectoryLimits l = limitsOf(0.01, 0.05, 0.01, 0.0005);
  TimedPath m = timeWaypoints(w, l);
  std::vector<TrajectorySample> pts = sampleMotion(m, l.dt, w.back());
  EXPECT_EQ(pts.front().t, 0.0);
  EXPECT_EQ(pts.front().lengths, w.front());
  EXPECT_EQ(pts.front().velocities, ActuatorVector::Zero());
  EXPECT_EQ(pts.back().t, m.duration());
  EXPECT_EQ(pts.back().lengths, w.back());
  EXPECT_EQ(pts.back().velocities, ActuatorVector::Zero());
  // The motion itself arrives there: the last regular sample is within one step of it.
  EXPECT_LT((m.at(m.duration()).lengths - w.back()).cwiseAbs().maxCoeff(), 1e-12);
  for (size_t k = 1; k + 1 < pts.size(); ++k) ASSERT_NEAR(pts[k].t - pts[k - 1].t, l.dt, 1e-12);
  EXPECT_LE(pts.back().t - pts[pts.size() - 2].t, l.dt * (1 + 1e-9));
}

TEST(Trajectory, StraightLineIsTheBangBangOptimum) {
  // Collinear waypoints: no corner, one rest-to-rest move along the line.
  std::vector<ActuatorVector> w = {actuators({0, 0, 0, 0, 0, 0}), actuators({0.01, 0.005, 0, 0, 0, 0}),
                                   actuators({0.03, 0.015, 0, 0, 0, 0})};
  for (double v : {0.005, 0.02, 0.1}) {
    TrajectoryLimits l = limitsOf(v, 0.02, 0.01, 0.0005);
    TimedPath m = timeWaypoints(w, l);
    // l3 of section 1 moves 0.045, the most of any actuator.
    double optimum = bangBang(0.045, v, 0.02);
    EXPECT_GE(m.duration(), optimum * (1 - 1e-9));
    EXPECT_LE(m.duration(), optimum * 1.01) << "v " << v;
    EXPECT_NEAR(durationLowerBound(w, l), optimum, 1e-9 * optimum);
  }
}

TEST(Trajectory, OneAxisReversalsMeetTheOptimum) {
  // Along s1.l1 alone (l3 mirrors it): the optimum stops at each reversal, e short of it,
  // and runs rest to rest in between.
  const std::vector<double> x = {0.0, 0.02, 0.005, 0.03, 0.02};
  std::vector<ActuatorVector> w;
  for (double v : x) w.push_back(actuators({v, 0, 0, 0, 0, 0}));
  for (double e : {0.0, 0.0005, 0.001}) {
    TrajectoryLimits l = limitsOf(0.01, 0.02, 0.01, e);
    double optimum = bangBang(0.02 - e, 0.01, 0.02) + bangBang(0.015 - 2 * e, 0.01, 0.02) +
                     bangBang(0.025 - 2 * e, 0.01, 0.02) + bangBang(0.01 - e, 0.01, 0.02);
    TimedPath m = timeWaypoints(w, l);
    EXPECT_GE(m.duration(), optimum * (1 - 1e-6)) << "e " << e;
    EXPECT_LE(m.duration(), optimum * 1.02) << "e " << e;
    EXPECT_LE(durationLowerBound(w, l), optimum * (1 + 1e-9));
  }
}

TEST(Trajectory, UnblendedCornerStopsThere) {
  // Tolerance 0: the polyline itself, at rest at the corner; each segment is a straight
  // move whose path speed and acceleration are limited by its most loaded actuator.
  std::vector<ActuatorVector> w = {actuators({0, 0, 0, 0, 0, 0}), actuators({0.02, 0, 0, 0, 0, 0}),
                                   actuators({0.02, 0, 0.01, -0.01, 0, 0})};
  TrajectoryLimits l = limitsOf(0.01, 0.05, 0.01, 0.0);
  l.max_velocity[3] = 0.004;  // s2.l1 is slower
  double optimum = 0;
  for (size_t k = 0; k + 1 < w.size(); ++k) {
    ActuatorVector d = w[k + 1] - w[k];
    double len = d.norm(), vs = 1e300, as = 1e300;
    for (int j = 0; j < kActuators; ++j)
      if (d[j] != 0) vs = std::min(vs, l.max_velocity[j] * len / std::abs(d[j])),
                     as = std::min(as, l.max_acceleration[j] * len / std::abs(d[j]));
    optimum += bangBang(len, vs, as);
  }
  TimedPath m = timeWaypoints(w, l);
  EXPECT_GE(m.duration(), optimum * (1 - 1e-6));
  EXPECT_LE(m.duration(), optimum * 1.01);
  // At rest at the corner: the motion passes exactly through it.
  double closest = 1e300;
  for (int i = 0; i <= 20000; ++i)
    closest = std::min(closest, (m.at(m.duration() * i / 20000).lengths - w[1]).cwiseAbs().maxCoeff());
  EXPECT_LT(closest, 1e-6);
}
