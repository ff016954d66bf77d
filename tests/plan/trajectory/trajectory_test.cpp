// Timed trajectories (docs/spec.md 10.4) against their definition: limits (also by finite
// differences of the samples), tolerance at every waypoint, exact ends at rest, and the
// duration against closed-form optima and a brute-force LP over discretized time.
#include <gtest/gtest.h>

#include <glpk.h>

#include <random>

#include "roadmap/trajectory/trajectory.h"

using namespace roadmap;

namespace {

using A9 = Actuators<9>;

TrajectoryLimits limitsOf(double v, double a, double dt, double e) {
  TrajectoryLimits l;
  l.max_velocity = {v};
  l.max_acceleration = {a};
  l.dt = dt;
  l.path_tolerance = e;
  return l;
}

// An actuator vector of the three-section arm from the independent lengths (l1, l2 per section).
A9 actuators(std::array<double, 6> six) {
  return fixedActuators<9>(ArmLengths{SectionLengths{six[0], six[1]}, {six[2], six[3]}, {six[4], six[5]}});
}

template <int A>
TimedPath<A> timeWaypoints(const std::vector<Actuators<A>>& w, const TrajectoryLimits& l,
                           std::vector<double> tol = {}) {
  if (tol.empty()) tol.assign(w.size(), l.path_tolerance);
  Actuators<A> v, a;
  for (int j = 0; j < A; ++j) v[j] = l.velocity(j), a[j] = l.acceleration(j);
  return TimedPath<A>(blendCorners<A>(w, tol), v, a);
}

template <int A>
std::vector<TrajectorySample> sampleMotion(const TimedPath<A>& m, double dt, const Actuators<A>& end) {
  return sampleMotion(TimedMotion(m), dt, ActuatorVector(end));
}

template <int A>
double durationLowerBound(const std::vector<Actuators<A>>& w, const TrajectoryLimits& l) {
  return durationLowerBound(std::vector<ActuatorVector>(w.begin(), w.end()), l);
}

// Random walk of the 2 A / 3 independent lengths, steps of up to `step` per actuator.
template <int A>
std::vector<Actuators<A>> randomWaypoints(std::mt19937& rng, int n, double step) {
  std::uniform_real_distribution<double> d(-step, step);
  ArmLengths x(A / 3, SectionLengths{0, 0});
  std::vector<Actuators<A>> w;
  for (int k = 0; k < n; ++k) {
    w.push_back(fixedActuators<A>(x));
    for (SectionLengths& s : x)
      for (double& c : s) c = std::clamp(c + d(rng), -0.035, 0.035);
  }
  return w;
}

TrajectoryLimits randomLimits(std::mt19937& rng, int actuators) {
  std::uniform_real_distribution<double> v(0.003, 0.03), a(0.01, 0.2), e(0.0, 0.002);
  TrajectoryLimits l;
  l.max_velocity.resize(actuators);
  l.max_acceleration.resize(actuators);
  for (int j = 0; j < actuators; ++j) l.max_velocity[j] = v(rng), l.max_acceleration[j] = a(rng);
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
    const int actuators = static_cast<int>(p.lengths.size());
    for (int i = 0; i < actuators / 3; ++i) ASSERT_EQ(p.lengths[3 * i + 2], -(p.lengths[3 * i] + p.lengths[3 * i + 1]));
    for (int j = 0; j < actuators; ++j) {
      ASSERT_LE(std::abs(p.velocities[j]), l.velocity(j) * slack) << "sample " << k << " actuator " << j;
      ASSERT_LE(std::abs(p.accelerations[j]), l.acceleration(j) * slack) << "sample " << k;
    }
    if (k == 0) continue;
    double h1 = p.t - pts[k - 1].t;
    ASSERT_GT(h1, 0);
    ActuatorVector v1 = (p.lengths - pts[k - 1].lengths) / h1;
    for (int j = 0; j < actuators; ++j) ASSERT_LE(std::abs(v1[j]), l.velocity(j) * slack) << "difference " << k;
    if (k < 2) continue;
    double h0 = pts[k - 1].t - pts[k - 2].t;
    ActuatorVector v0 = (pts[k - 1].lengths - pts[k - 2].lengths) / h0;
    ActuatorVector acc = 2 * (v1 - v0) / (h0 + h1);  // second divided difference
    for (int j = 0; j < actuators; ++j)
      ASSERT_LE(std::abs(acc[j]), l.acceleration(j) * slack + 1e-12 / (h0 * h1)) << "second difference " << k;
  }
}

// Every interior waypoint is passed within e (all actuators at one time), in order.
void expectPassesWaypoints(const TimedMotion& m, const std::vector<ActuatorVector>& w, double e) {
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
template <int A>
void expectPassesWaypoints(const TimedPath<A>& m, const std::vector<Actuators<A>>& w, double e) {
  expectPassesWaypoints(TimedMotion(m), std::vector<ActuatorVector>(w.begin(), w.end()), e);
}

// Random paths of an arm of A actuators within random per-actuator limits.
template <int A>
void checkRandomPaths(uint32_t seed, int trials) {
  std::mt19937 rng(seed);
  for (int trial = 0; trial < trials; ++trial) {
    std::vector<Actuators<A>> w = randomWaypoints<A>(rng, 3 + trial % 12, 0.004);
    TrajectoryLimits l = randomLimits(rng, A);
    std::vector<double> tol(w.size(), l.path_tolerance);
    if (trial % 3 == 0)  // some corners kept, as when blends are shrunk away
      for (size_t k = 1; k < w.size(); k += 2) tol[k] = 0;
    TimedPath<A> m = timeWaypoints<A>(w, l, tol);
    std::vector<TrajectorySample> pts = sampleMotion<A>(m, l.dt, w.back());
    ASSERT_EQ(pts.size(), sampleCount(m.duration(), l.dt));
    ASSERT_EQ(pts.front().lengths.size(), A);
    expectWithinLimits(pts, l);
    // The continuous motion too, much denser than dt.
    std::vector<TrajectorySample> dense = sampleMotion<A>(m, m.duration() / 5000, w.back());
    expectWithinLimits(dense, l);
    expectPassesWaypoints<A>(m, w, l.path_tolerance);
    EXPECT_GE(m.duration(), durationLowerBound<A>(w, l) * (1 - 1e-9)) << "trial " << trial;
  }
}

}  // namespace

TEST(Trajectory, RandomPathsStayWithinLimitsAndPassEveryWaypoint) { checkRandomPaths<9>(7, 30); }

TEST(Trajectory, RandomPathsOfTwoAndFourSectionsStayWithinLimitsAndPassEveryWaypoint) {
  checkRandomPaths<6>(13, 20);
  checkRandomPaths<12>(17, 20);
}

TEST(Trajectory, StartsAndEndsExactlyAtRest) {
  std::mt19937 rng(11);
  std::vector<A9> w = randomWaypoints<9>(rng, 10, 0.005);
  TrajectoryLimits l = limitsOf(0.01, 0.05, 0.01, 0.0005);
  TimedPath<9> m = timeWaypoints<9>(w, l);
  std::vector<TrajectorySample> pts = sampleMotion<9>(m, l.dt, w.back());
  EXPECT_EQ(pts.front().t, 0.0);
  EXPECT_EQ(pts.front().lengths, ActuatorVector(w.front()));
  EXPECT_EQ(pts.front().velocities, ActuatorVector::Zero(9));
  EXPECT_EQ(pts.back().t, m.duration());
  EXPECT_EQ(pts.back().lengths, ActuatorVector(w.back()));
  EXPECT_EQ(pts.back().velocities, ActuatorVector::Zero(9));
  // The motion itself arrives there: the last regular sample is within one step of it.
  EXPECT_LT((m.at(m.duration()).lengths - w.back()).cwiseAbs().maxCoeff(), 1e-12);
  for (size_t k = 1; k + 1 < pts.size(); ++k) ASSERT_NEAR(pts[k].t - pts[k - 1].t, l.dt, 1e-12);
  EXPECT_LE(pts.back().t - pts[pts.size() - 2].t, l.dt * (1 + 1e-9));
}

TEST(Trajectory, StraightLineIsTheBangBangOptimum) {
  // Collinear waypoints: no corner, one rest-to-rest move along the line.
  std::vector<A9> w = {actuators({0, 0, 0, 0, 0, 0}), actuators({0.01, 0.005, 0, 0, 0, 0}),
                       actuators({0.03, 0.015, 0, 0, 0, 0})};
  for (double v : {0.005, 0.02, 0.1}) {
    TrajectoryLimits l = limitsOf(v, 0.02, 0.01, 0.0005);
    TimedPath<9> m = timeWaypoints<9>(w, l);
    // l3 of section 1 moves 0.045, the most of any actuator.
    double optimum = bangBang(0.045, v, 0.02);
    EXPECT_GE(m.duration(), optimum * (1 - 1e-9));
    EXPECT_LE(m.duration(), optimum * 1.001) << "v " << v;
    EXPECT_NEAR(durationLowerBound<9>(w, l), optimum, 1e-9 * optimum);
  }
}

TEST(Trajectory, OneAxisReversalsMeetTheOptimum) {
  // Along s1.l1 alone (l3 mirrors it): the optimum stops at each reversal, e short of it,
  // and runs rest to rest in between.
  const std::vector<double> x = {0.0, 0.02, 0.005, 0.03, 0.02};
  std::vector<A9> w;
  for (double v : x) w.push_back(actuators({v, 0, 0, 0, 0, 0}));
  for (double e : {0.0, 0.0005, 0.001}) {
    TrajectoryLimits l = limitsOf(0.01, 0.02, 0.01, e);
    double optimum = bangBang(0.02 - e, 0.01, 0.02) + bangBang(0.015 - 2 * e, 0.01, 0.02) +
                     bangBang(0.025 - 2 * e, 0.01, 0.02) + bangBang(0.01 - e, 0.01, 0.02);
    TimedPath<9> m = timeWaypoints<9>(w, l);
    EXPECT_GE(m.duration(), optimum * (1 - 1e-6)) << "e " << e;
    EXPECT_LE(m.duration(), optimum * 1.001) << "e " << e;
    // In one axis the bound is the optimum itself.
    EXPECT_NEAR(durationLowerBound<9>(w, l), optimum, 1e-9 * optimum);
  }
}

TEST(Trajectory, UnblendedCornerStopsThere) {
  // Tolerance 0: the polyline itself, at rest at the corner; each segment is a straight
  // move whose path speed and acceleration are limited by its most loaded actuator.
  std::vector<A9> w = {actuators({0, 0, 0, 0, 0, 0}), actuators({0.02, 0, 0, 0, 0, 0}),
                       actuators({0.02, 0, 0.01, -0.01, 0, 0})};
  TrajectoryLimits l = limitsOf(0.01, 0.05, 0.01, 0.0);
  l.max_velocity.assign(9, 0.01);
  l.max_velocity[3] = 0.004;  // s2.l1 is slower
  double optimum = 0;
  for (size_t k = 0; k + 1 < w.size(); ++k) {
    A9 d = w[k + 1] - w[k];
    double len = d.norm(), vs = 1e300, as = 1e300;
    for (int j = 0; j < 9; ++j)
      if (d[j] != 0)
        vs = std::min(vs, l.velocity(j) * len / std::abs(d[j])),
        as = std::min(as, l.acceleration(j) * len / std::abs(d[j]));
    optimum += bangBang(len, vs, as);
  }
  TimedPath<9> m = timeWaypoints<9>(w, l);
  EXPECT_GE(m.duration(), optimum * (1 - 1e-6));
  EXPECT_LE(m.duration(), optimum * 1.001);
  // At rest at the corner: the motion passes exactly through it.
  double closest = 1e300;
  for (int i = 0; i <= 20000; ++i)
    closest = std::min(closest, (m.at(m.duration() * i / 20000).lengths - w[1]).cwiseAbs().maxCoeff());
  EXPECT_LT(closest, 1e-6);
}

namespace {

// The exact reference: the time-optimal motion over discretized time, by linear
// programming (GLPK). Axes are independent lengths; `actuators` maps them to the
// constrained actuators (rows of coefficients). M steps of h: positions y_0..y_M with
// |y_i+1 - y_i| <= v h, second differences <= a h^2, at rest before y_0 and after y_M
// (the C1 motion whose velocity interpolates the differences lasts (M + 1) h and stays
// within v h / 2 of the y_i), y_m within e of the interior waypoint, and every y_i within e
// of the polyline (per actuator): y_i = w_k + lambda_i (w_k+1 - w_k) + r_i, |r_i| <= e,
// 0 <= lambda_i <= 1, for the steps between the passings of w_k and w_k+1. The same problem
// as the blended path's (which stays within e of the polyline), without fixing the path.
struct DiscreteProblem {
  std::vector<std::vector<double>> waypoints;  // per waypoint, one value per axis
  std::vector<std::vector<double>> actuators;  // per actuator, one coefficient per axis
  double v, a, e;
};

bool discreteFeasible(const DiscreteProblem& p, int steps, double h, const std::vector<int>& pass_step) {
  const int axes = static_cast<int>(p.waypoints[0].size()), n = steps + 1;
  glp_prob* lp = glp_create_prob();
  glp_add_cols(lp, (axes + 1) * n);
  auto col = [&](int axis, int i) { return 1 + axis * n + i; };  // axis == axes: lambda_i
  for (int i = 0; i < n; ++i) glp_set_col_bnds(lp, col(axes, i), GLP_DB, 0, 1);
  for (int ax = 0; ax < axes; ++ax)
    for (int i = 0; i < n; ++i) {
      if (i == 0)
        glp_set_col_bnds(lp, col(ax, i), GLP_FX, p.waypoints.front()[ax], 0);
      else if (i == steps)
        glp_set_col_bnds(lp, col(ax, i), GLP_FX, p.waypoints.back()[ax], 0);
      else
        glp_set_col_bnds(lp, col(ax, i), GLP_FR, 0, 0);
    }
  // One row: sum_k w_k * (actuator value at step i_k) within [lo, hi].
  auto addRow = [&](const std::vector<double>& c, std::vector<std::pair<int, double>> terms, double lo, double hi) {
    int row = glp_add_rows(lp, 1);
    std::vector<int> idx{0};
    std::vector<double> val{0};
    for (auto [i, w] : terms)
      for (int ax = 0; ax < axes; ++ax)
        if (c[ax] != 0) idx.push_back(col(ax, i)), val.push_back(w * c[ax]);
    glp_set_mat_row(lp, row, static_cast<int>(idx.size()) - 1, idx.data(), val.data());
    glp_set_row_bnds(lp, row, GLP_DB, lo, hi);
  };
  std::vector<int> passings = pass_step;
  passings.insert(passings.begin(), 0);
  passings.push_back(steps + 1);
  for (const std::vector<double>& c : p.actuators) {
    for (size_t k = 0; k + 1 < passings.size(); ++k) {
      double from = 0, along = 0;
      for (int ax = 0; ax < axes; ++ax)
        from += c[ax] * p.waypoints[k][ax], along += c[ax] * (p.waypoints[k + 1][ax] - p.waypoints[k][ax]);
      for (int i = passings[k]; i < passings[k + 1]; ++i) {
        int row = glp_add_rows(lp, 1);
        std::vector<int> idx{0};
        std::vector<double> val{0};
        for (int ax = 0; ax < axes; ++ax)
          if (c[ax] != 0) idx.push_back(col(ax, i)), val.push_back(c[ax]);
        idx.push_back(col(axes, i)), val.push_back(-along);
        glp_set_mat_row(lp, row, static_cast<int>(idx.size()) - 1, idx.data(), val.data());
        glp_set_row_bnds(lp, row, GLP_DB, from - p.e, from + p.e);
      }
    }
    for (int i = 0; i < steps; ++i) addRow(c, {{i + 1, 1}, {i, -1}}, -p.v * h, p.v * h);
    for (int i = 1; i < steps; ++i) addRow(c, {{i + 1, 1}, {i, -2}, {i - 1, 1}}, -p.a * h * h, p.a * h * h);
    addRow(c, {{1, 1}, {0, -1}}, -p.a * h * h, p.a * h * h);
    addRow(c, {{steps, 1}, {steps - 1, -1}}, -p.a * h * h, p.a * h * h);
    for (size_t k = 0; k < pass_step.size(); ++k) {
      double target = 0;
      for (int ax = 0; ax < axes; ++ax) target += c[ax] * p.waypoints[k + 1][ax];
      addRow(c, {{pass_step[k], 1}}, target - p.e, target + p.e);
    }
  }
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_ON;
  bool ok = glp_simplex(lp, &parm) == 0 && glp_get_status(lp) == GLP_OPT;
  glp_delete_prob(lp);
  return ok;
}

// The least (M + 1) h over passing steps m (brute force) and h (bisection), one interior
// waypoint. Solved in millimetres: in metres the bounds a h^2 come near GLPK's tolerances.
double discreteOptimum(DiscreteProblem p, int steps) {
  for (std::vector<double>& w : p.waypoints)
    for (double& x : w) x *= 1000;
  p.v *= 1000, p.a *= 1000, p.e *= 1000;
  double best_h = 1e3;
  for (int m = 1; m < steps; ++m) {
    if (!discreteFeasible(p, steps, best_h, {m})) continue;
    double lo = 0, hi = best_h;
    while (hi - lo > 1e-4 * hi) {
      double mid = 0.5 * (lo + hi);
      (discreteFeasible(p, steps, mid, {m}) ? hi : lo) = mid;
    }
    best_h = hi;
  }
  return (steps + 1) * best_h;
}

}  // namespace

TEST(Trajectory, CornerAgainstTheExactDiscreteOptimum) {
  // Two independent axes (s1.l1 and s2.l1, their l3 mirror them), and two coupled ones
  // (s1.l1, s1.l2 with l3 = -(l1 + l2) limited too); one corner each.
  struct Case {
    std::array<int, 2> axis;  // indices into the six independent lengths
    std::vector<std::vector<double>> w;
    double e;
  };
  const std::vector<Case> cases = {
      {{0, 2}, {{0, 0}, {0.02, 0}, {0.02, 0.02}}, 0.0005},
      {{0, 2}, {{0, 0}, {0.02, 0.005}, {0.0, 0.015}}, 0.001},
      {{0, 1}, {{0, 0}, {0.015, -0.005}, {0.01, 0.01}}, 0.0005},
  };
  const double v = 0.01, a = 0.02;
  for (size_t c = 0; c < cases.size(); ++c) {
    const Case& k = cases[c];
    DiscreteProblem p{k.w, {}, v, a, k.e};
    if (k.axis[1] == 1)
      p.actuators = {{1, 0}, {0, 1}, {-1, -1}};
    else
      p.actuators = {{1, 0}, {0, 1}};
    std::vector<A9> w;
    for (const std::vector<double>& q : k.w) {
      std::array<double, 6> six{};
      six[k.axis[0]] = q[0];
      six[k.axis[1]] = q[1];
      w.push_back(actuators(six));
    }
    TrajectoryLimits l = limitsOf(v, a, 0.01, k.e);
    double ours = timeWaypoints<9>(w, l).duration(), exact = discreteOptimum(p, 60);
    double bound = durationLowerBound<9>(w, l);
    RecordProperty("case" + std::to_string(c), std::to_string(ours / exact));
    std::printf("case %zu: ours %.4f s, exact discrete %.4f s, lower bound %.4f s\n", c, ours, exact, bound);
    EXPECT_GE(ours, exact * 0.97) << "case " << c;  // the discrete optimum is within a few % of the continuous one
    EXPECT_LE(ours, exact * 1.06) << "case " << c;  // measured: 1.00 to 1.03
    EXPECT_LE(bound, exact * 1.01) << "case " << c;
  }
}

namespace {

// An arm of one section per backbone length (joints straight), and its default sampling.
RobotDescription armOf(const std::vector<double>& backbone) {
  RobotDescription robot;
  robot.sections = PerSection<SectionGeometry>(static_cast<int>(backbone.size()));
  for (size_t i = 0; i < backbone.size(); ++i) robot.sections[static_cast<int>(i)].L = backbone[i];
  return robot;
}
Discretization samplingOf(const RobotDescription& robot) {
  Discretization d;
  d.sections = PerSection<SectionSampling>(robot.sectionCount());
  return d;
}

// Smallest distance from the sphere to the arm minus arm_radius, by dense sampling of the arcs.
double sampledClearance(const ArmLengths& l, const RobotDescription& robot, const Sphere& s, double arm_radius) {
  ArmPose pose = forwardKinematics(l, robot);
  double best = 1e300;
  for (int i = 0; i < robot.sectionCount(); ++i)
    for (int k = 0; k <= 200; ++k) {
      Eigen::Vector3d p = applyFrame(pose.section_base[i], sectionPoint(pose.arcs[i], robot.sections[i].L, k / 200.0));
      best = std::min(best, (p - s.center()).norm() - s.radius() - arm_radius);
    }
  return best;
}

double motionClearance(const TimedMotion& m, const RobotDescription& robot, const Sphere& s, double arm_radius, int n) {
  double best = 1e300;
  for (int i = 0; i <= n; ++i)
    best = std::min(best, sampledClearance(armLengths(m.at(m.duration() * i / n).lengths), robot, s, arm_radius));
  return best;
}

template <int A>
double polylineClearance(const std::vector<Actuators<A>>& w, const RobotDescription& robot, const Sphere& s,
                         double arm_radius, int per_segment) {
  double best = 1e300;
  for (size_t k = 0; k + 1 < w.size(); ++k)
    for (int i = 0; i <= per_segment; ++i)
      best = std::min(best, sampledClearance(fixedArmLengths<A>(w[k] + (w[k + 1] - w[k]) * (double(i) / per_segment)),
                                             robot, s, arm_radius));
  return best;
}

template <int A>
std::vector<ArmLengths> lengthsOf(const std::vector<Actuators<A>>& w) {
  std::vector<ArmLengths> out;
  for (const Actuators<A>& v : w) out.push_back(fixedArmLengths<A>(v));
  return out;
}

// A sphere on the arm where the blend of a wide tolerance cuts the corner, clear of the
// polyline: the blend must shrink and the motion stay clear (dense sampling).
template <int A>
void expectCollidingBlendsShrunk(const RobotDescription& robot, uint32_t seed) {
  ASSERT_EQ(3 * robot.sectionCount(), A);
  const Discretization disc = samplingOf(robot);
  const double arm_radius = 0.005;
  std::mt19937 rng(seed);
  int tried = 0, found = 0;
  for (; tried < 200 && found < 3; ++tried) {
    std::vector<Actuators<A>> w = randomWaypoints<A>(rng, 3, 0.02);
    TrajectoryLimits l = limitsOf(0.01, 0.05, 0.01, 0.004);
    BlendedPath<A> wide = blendCorners<A>(w, std::vector<double>(3, l.path_tolerance));
    const PathPiece<A>* blend = nullptr;
    for (const PathPiece<A>& p : wide.pieces) blend = p.corner == 1 ? &p : blend;
    if (!blend) continue;
    ArmPose mid = forwardKinematics(fixedArmLengths<A>(blend->at(blend->length / 2)), robot);
    const int last = robot.sectionCount() - 1;
    auto sphere = std::make_shared<Sphere>(
        applyFrame(mid.section_base[last], sectionPoint(mid.arcs[last], robot.sections[last].L, 0.7)), 0.004);
    if (polylineClearance<A>(w, robot, *sphere, arm_radius, 400) < 0.002) continue;  // the polyline must be clear
    ++found;
    const ObstacleList obstacles{sphere}, none;
    PlannedMotion pm = planMotion(lengthsOf<A>(w), l, ValidityChecker(robot, disc, obstacles, arm_radius));
    EXPECT_TRUE(pm.clearance.clear);
    EXPECT_EQ(pm.corners_reduced, 1);
    EXPECT_LT(pm.corner_tolerance[1], l.path_tolerance);
    EXPECT_GT(motionClearance(pm.motion, robot, *sphere, arm_radius, 4000), 0);
    EXPECT_GT(pm.clearance.min_clearance, 0);
    // Without the sphere the blend keeps its tolerance.
    PlannedMotion free = planMotion(lengthsOf<A>(w), l, ValidityChecker(robot, disc, none, arm_radius));
    EXPECT_EQ(free.corners_reduced, 0);
    EXPECT_LT(free.motion.duration(), pm.motion.duration());
  }
  EXPECT_EQ(found, 3) << "after " << tried << " random corners";
}

// Random paths and spheres: whenever the motion is certified clear, dense sampling agrees;
// and the certified clearance never exceeds the sampled one.
template <int A>
void expectClearVerdictsHold(const RobotDescription& robot, uint32_t seed) {
  const Discretization disc = samplingOf(robot);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> c(-0.25, 0.25), r(0.01, 0.05);
  int clear = 0;
  for (int trial = 0; trial < 25; ++trial) {
    std::vector<Actuators<A>> w = randomWaypoints<A>(rng, 6, 0.01);
    auto sphere = std::make_shared<Sphere>(Eigen::Vector3d(c(rng), c(rng), 0.2 + c(rng)), r(rng));
    TrajectoryLimits l = limitsOf(0.01, 0.05, 0.01, 0.002);
    const ObstacleList obstacles{sphere};
    PlannedMotion pm = planMotion(lengthsOf<A>(w), l, ValidityChecker(robot, disc, obstacles, 0.003));
    if (!pm.clearance.clear) continue;
    ++clear;
    double sampled = motionClearance(pm.motion, robot, *sphere, 0.003, 1500);
    EXPECT_GT(sampled, 0) << "trial " << trial;
    EXPECT_LE(pm.clearance.min_clearance, sampled + 1e-9) << "trial " << trial;
  }
  EXPECT_GE(clear, 8);
}

const RobotDescription kTwoSections = armOf({0.12, 0.18}), kFourSections = armOf({0.1, 0.14, 0.08, 0.12});

}  // namespace

TEST(Trajectory, BlendThatWouldCollideIsShrunk) {
  expectCollidingBlendsShrunk<9>(RobotDescription(), 5);
  expectCollidingBlendsShrunk<6>(kTwoSections, 6);
  expectCollidingBlendsShrunk<12>(kFourSections, 8);
}

TEST(Trajectory, ClearVerdictsHoldUnderDenseSampling) {
  expectClearVerdictsHold<9>(RobotDescription(), 9);
  expectClearVerdictsHold<6>(kTwoSections, 10);
  expectClearVerdictsHold<12>(kFourSections, 12);
}

TEST(Trajectory, PlannedMotionsOfTwoAndFourSectionArmsKeepTheirLimitsWaypointsAndClearance) {
  // The public entry on arms whose sections differ: every sample (and its finite differences) within
  // the per-actuator limits, the ends exact, every waypoint passed within the tolerance, and a motion
  // certified clear is clear under the motion room's own check of the polyline through dense samples.
  int clear = 0;
  for (const RobotDescription* robot : {&kTwoSections, &kFourSections}) {
    const int n = robot->sectionCount();
    const Discretization disc = samplingOf(*robot);
    std::mt19937 rng(21 + n);
    std::uniform_real_distribution<double> c(-0.2, 0.2), r(0.01, 0.04);
    for (int trial = 0; trial < 8; ++trial) {
      std::vector<ArmLengths> w;
      if (n == 2)
        w = lengthsOf<6>(randomWaypoints<6>(rng, 4 + trial, 0.008));
      else
        w = lengthsOf<12>(randomWaypoints<12>(rng, 4 + trial, 0.008));
      TrajectoryLimits l = randomLimits(rng, 3 * n);
      const auto sphere = std::make_shared<Sphere>(Eigen::Vector3d(c(rng), c(rng), 0.15 + c(rng)), r(rng));
      const ObstacleList obstacles{sphere};
      const ValidityChecker validity(*robot, disc, obstacles, 0.002);
      PlannedMotion pm = planMotion(w, l, validity);
      ASSERT_EQ(pm.motion.actuators(), 3 * n);
      std::vector<TrajectorySample> pts = sampleMotion(pm.motion, l.dt, pm.end);
      ASSERT_EQ(pts.size(), sampleCount(pm.motion.duration(), l.dt));
      expectWithinLimits(pts, l);
      expectWithinLimits(sampleMotion(pm.motion, pm.motion.duration() / 4000, pm.end), l);
      EXPECT_EQ(pts.front().lengths, actuatorVector(w.front()));
      EXPECT_EQ(pts.back().lengths, actuatorVector(w.back()));
      EXPECT_EQ(pts.back().velocities, ActuatorVector::Zero(3 * n));
      expectPassesWaypoints(pm.motion, distinctWaypoints(w), l.path_tolerance);
      EXPECT_GE(pm.motion.duration(), pm.lower_bound * (1 - 1e-9));
      if (!pm.clearance.clear) continue;
      ++clear;
      std::vector<ArmLengths> dense;
      for (int i = 0; i <= 2000; ++i)
        dense.push_back(armLengths(pm.motion.at(pm.motion.duration() * i / 2000).lengths));
      EXPECT_TRUE(checkPath(dense, *robot, obstacles, 0.002).clear) << n << " sections, trial " << trial;
      EXPECT_GT(motionClearance(pm.motion, *robot, *sphere, 0.002, 500), 0) << n << " sections, trial " << trial;
    }
  }
  EXPECT_GE(clear, 8);
}

TEST(Trajectory, LimitsOfAnotherArmAreRefused) {
  const Discretization disc = samplingOf(kTwoSections);
  const ObstacleList none;
  const ValidityChecker validity(kTwoSections, disc, none, 0.0);
  const std::vector<ArmLengths> w = {ArmLengths(2, SectionLengths{0, 0}), ArmLengths(2, SectionLengths{0.01, 0})};
  TrajectoryLimits l;
  l.max_velocity.assign(9, 0.01);  // three sections' worth
  try {
    planMotion(w, l, validity);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_velocity must hold 1 or 6 values, not 9"), std::string::npos) << e.what();
  }
  l.max_velocity.assign(6, 0.01);
  EXPECT_EQ(planMotion(w, l, validity).motion.actuators(), 6);
}

TEST(Trajectory, PastTheDeadlineTheMotionStopsAtEveryCornerOfTheCertifiedPolyline) {
  const RobotDescription robot;
  std::mt19937 rng(31);
  const std::vector<ArmLengths> lengths = lengthsOf<9>(randomWaypoints<9>(rng, 5, 0.01));
  TrajectoryLimits l = limitsOf(0.01, 0.05, 0.01, 0.002);
  const ObstacleList obstacles{std::make_shared<Sphere>(Eigen::Vector3d(0.3, 0.3, -0.2), 0.01)};
  const ValidityChecker validity(robot, Discretization{}, obstacles, 0.0);
  const Deadline passed(Deadline::Clock::now() - std::chrono::seconds(1));
  // Without a verdict on the polyline nothing is certified: timed out.
  PlannedMotion late = planMotion(lengths, l, validity, passed);
  EXPECT_TRUE(late.timed_out);
  EXPECT_FALSE(late.clearance.clear);
  // With one: the polyline, every inner corner kept exactly, the verdict given.
  MotionClearance polyline;
  polyline.min_clearance = 0.123;
  PlannedMotion stop = planMotion(lengths, l, validity, passed, &polyline);
  EXPECT_FALSE(stop.timed_out);
  EXPECT_TRUE(stop.clearance.clear);
  EXPECT_EQ(stop.clearance.min_clearance, 0.123);
  EXPECT_EQ(stop.corners_reduced, static_cast<int>(lengths.size()) - 2);
  for (size_t k = 1; k + 1 < stop.corner_tolerance.size(); ++k) EXPECT_EQ(stop.corner_tolerance[k], 0.0);
  ASSERT_TRUE(stop.motion.get<9>());
  for (const PathPiece<9>& p : stop.motion.get<9>()->path().pieces) EXPECT_LT(p.corner, 0);  // lines only
  // In time, the same request blends its corners.
  PlannedMotion blended = planMotion(lengths, l, validity, Deadline(), &polyline);
  EXPECT_FALSE(blended.timed_out);
  EXPECT_LT(blended.motion.duration(), stop.motion.duration());
}
