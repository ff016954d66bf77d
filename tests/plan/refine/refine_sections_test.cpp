// Refinement over arms of 1 to 5 sections, each of its own geometry and actuator range: the smooth kinematics
// against differences and an independent chain of docs/spec.md 1's transforms, the program's rows against
// differences, and refined answers (on synthetic seeds, and on small roadmaps of a two- and a four-section arm)
// checked from their lengths alone.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "path_solver.h"
#include "refine_kinematics.h"
#include "refine_problem.h"
#include "refine_references.h"
#include "roadmap/refine/refine.h"
#include "small_roadmap.h"

using namespace roadmap;
using namespace roadmap::refine;
using namespace roadmap::refine_references;

namespace {

// Five sections of different shape; an arm of n takes the first n.
RobotDescription mixedRobot(int n) {
  SectionGeometry kinds[5];
  kinds[0].L = 0.16, kinds[0].r = 0.0125, kinds[0].sigma = 0.01, kinds[0].gamma = 0.3;
  kinds[1].L = 0.11, kinds[1].r = 0.010, kinds[1].gamma = -0.5;
  kinds[1].ellipse.f = 0.0005;
  kinds[2].L = 0.13, kinds[2].r = 0.015, kinds[2].sigma = 0.02;
  kinds[3].L = 0.08, kinds[3].r = 0.009, kinds[3].sigma = 0.005, kinds[3].gamma = 1.1;
  kinds[3].ellipse.f = 0.0009;
  kinds[4].L = 0.06, kinds[4].r = 0.011;
  RobotDescription robot;
  robot.sections = PerSection<SectionGeometry>();
  for (int i = 0; i < n; ++i) robot.sections.push_back(kinds[i]);
  return robot;
}

// Each section's own range and grid (extra_samples more per actuator for a finer roadmap).
Discretization mixedDiscretization(int n, double cube, int extra_samples = 0) {
  const SectionSampling kinds[5] = {
      {8, -0.0392, 0.0392}, {7, -0.03, 0.03}, {6, -0.03125, 0.0390625}, {6, -0.04, 0.04}, {5, -0.025, 0.03}};
  Discretization disc;
  disc.sections = PerSection<SectionSampling>();
  for (int i = 0; i < n; ++i) {
    disc.sections.push_back(kinds[i]);
    disc.sections.back().samples_per_actuator += extra_samples;
  }
  disc.cube_size = cube;
  return disc;
}

double uniform(std::mt19937_64& rng, double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng); }

// A configuration inside every section's ellipse and range.
ArmLengths randomValid(const RobotDescription& robot, const Discretization& disc, std::mt19937_64& rng) {
  ArmLengths l(robot.sectionCount());
  for (int i = 0; i < robot.sectionCount(); ++i) {
    const SectionSampling& s = disc.sections[i];
    do {
      l[i] = {uniform(rng, s.length_min, s.length_max), uniform(rng, s.length_min, s.length_max)};
    } while (robot.sections[i].ellipse(l[i][0], l[i][1]) < 0);
  }
  return l;
}

// ---- kinematics ----

template <int D>
void checkKinematics(std::mt19937_64& rng) {
  const RobotDescription robot = mixedRobot(D / 2);
  for (int trial = 0; trial < 200; ++trial) {
    Bending<D> w;
    const double range = trial % 4 == 0 ? 0.04 : 2.5;  // small bendings take the series branch
    for (double& x : w) x = uniform(rng, -range, range);
    if (trial % 5 == 0) w[0] = w[1] = 0.0;  // a straight section
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Eigen::Matrix4d ref = referenceTipOfBending(w.data(), robot);
    const TipJet<D> tip = tipJet<D>(w, robot);
    const TangentJet<D> tangent = tangentJet<D>(w, robot);
    EXPECT_LT((tip.tip - ref.block<3, 1>(0, 3)).norm(), 1e-12) << "tip against the chain of T_i";
    EXPECT_LT((tangent.tangent - ref.block<3, 1>(0, 2)).norm(), 1e-12) << "tangent against the chain of T_i";
    EXPECT_TRUE(tipOf<D>(w, robot) == tip.tip) << "tipOf is tipJet's tip";
    // Differences of the smooth tip (the chain of T_i loses digits to lambda = L / phi near straight sections).
    const double h = 1e-6;
    for (int c = 0; c < D; ++c) {
      Bending<D> wp = w, wm = w;
      wp[c] += h;
      wm[c] -= h;
      const Eigen::Vector3d dtip = (tipOf<D>(wp, robot) - tipOf<D>(wm, robot)) / (2 * h);
      const Eigen::Vector3d dtangent = (tangentJet<D>(wp, robot).tangent - tangentJet<D>(wm, robot).tangent) / (2 * h);
      EXPECT_LT((tip.J.col(c) - dtip).norm(), 1e-7) << "tip column " << c;
      EXPECT_LT((tangent.J.col(c) - dtangent).norm(), 1e-7) << "tangent column " << c;
    }
  }
}

TEST(RefineSectionsTest, TipAndTangentJetsMatchTheSpecChainAndDifferences) {
  std::mt19937_64 rng(5);
  for (int n = 1; n <= kMaxSections; ++n) {
    SCOPED_TRACE(std::to_string(n) + " sections");
    withSectionVariables(n, [&](auto d) { checkKinematics<decltype(d)::value>(rng); });
  }
}

template <int D>
void checkBending(std::mt19937_64& rng) {
  const RobotDescription robot = mixedRobot(D / 2);
  const Discretization disc = mixedDiscretization(D / 2, 0.02);
  for (int trial = 0; trial < 50; ++trial) {
    const ArmLengths l = randomValid(robot, disc, rng);
    const Bending<D> w = bendingOfLengths<D>(l, robot);
    const ArmLengths back = lengthsOfBending<D>(w, robot);
    ASSERT_EQ(back.size(), D / 2);
    for (int i = 0; i < D / 2; ++i) {
      double theta, phi;
      specArc(l[i][0], l[i][1], robot.sections[i].r, theta, phi);
      EXPECT_NEAR(w[2 * i], phi * std::cos(theta), 1e-12) << "section " << i;
      EXPECT_NEAR(w[2 * i + 1], phi * std::sin(theta), 1e-12) << "section " << i;
      EXPECT_NEAR(back[i][0], l[i][0], 1e-17);
      EXPECT_NEAR(back[i][1], l[i][1], 1e-17);
    }
  }
}

TEST(RefineSectionsTest, BendingUsesEachSectionsRadius) {
  std::mt19937_64 rng(6);
  for (int n = 1; n <= kMaxSections; ++n) {
    SCOPED_TRACE(std::to_string(n) + " sections");
    withSectionVariables(n, [&](auto d) { checkBending<decltype(d)::value>(rng); });
  }
}

TEST(RefineSectionsTest, SectionCountsOutsideOneToFiveAreRefused) {
  for (int n : {0, 6}) {
    const std::string e = roadmap::testing::errorOf([&] { withSectionVariables(n, [](auto) { return 0; }); });
    EXPECT_NE(e.find("not " + std::to_string(n)), std::string::npos) << e;
  }
  const RobotDescription robot = mixedRobot(2);
  ProblemSpec spec;
  spec.robot = &robot;
  spec.disc = mixedDiscretization(3, 0.02);
  spec.start = ArmLengths(2, {0.0, 0.0});
  const std::string e = roadmap::testing::errorOf([&] { makePathProblem(spec); });
  EXPECT_NE(e.find("the discretization has 3 sections, the robot 2"), std::string::npos) << e;
  spec.disc = mixedDiscretization(2, 0.02);
  spec.start = ArmLengths(3, {0.0, 0.0});
  const std::string s = roadmap::testing::errorOf([&] { makePathProblem(spec); });
  EXPECT_NE(s.find("the start has 3 sections, the robot 2"), std::string::npos) << s;
}

// ---- the program ----

// A spec with a box around each waypoint's tip and the direction on the last.
ProblemSpec boxedSpec(const RobotDescription& robot, const Discretization& disc, const ArmLengths& start,
                      const std::vector<ArmLengths>& wps, Metric metric, const ObstacleList* none) {
  ProblemSpec spec;
  spec.robot = &robot;
  spec.disc = disc;
  spec.metric = metric;
  spec.start = start;
  spec.obstacles = none;
  for (const ArmLengths& l : wps) {
    const Eigen::Vector3d lo = referenceTipOfLengths(l, robot).block<3, 1>(0, 3) - Eigen::Vector3d::Constant(0.004);
    spec.boxes.push_back(TipBox{lo, lo + Eigen::Vector3d::Constant(disc.cube_size)});
  }
  spec.end_direction = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  spec.end_cos_tolerance = std::cos(0.4);
  return spec;
}

TEST(RefineSectionsTest, ConstraintRowsAndObjectiveMatchDifferencesForEverySectionCount) {
  std::mt19937_64 rng(7);
  const ObstacleList none;
  for (int n = 1; n <= kMaxSections; ++n)
    for (Metric metric : {Metric::Angles, Metric::Actuator}) {
      SCOPED_TRACE(std::to_string(n) + " sections, " + metricName(metric));
      const RobotDescription robot = mixedRobot(n);
      const Discretization disc = mixedDiscretization(n, 0.02);
      const std::vector<ArmLengths> wps = {randomValid(robot, disc, rng), randomValid(robot, disc, rng)};
      const auto problem = makePathProblem(boxedSpec(robot, disc, randomValid(robot, disc, rng), wps, metric, &none));
      const int vars = problem->varsPerWaypoint(), rows = problem->rowsPerWaypoint();
      ASSERT_EQ(vars, 2 * n);
      ASSERT_EQ(rows, 7 + 6 * n);
      ASSERT_EQ(problem->directionRow(), rows - 1);
      ASSERT_EQ(problem->dims(), 2 * vars);
      std::vector<double> x = problem->encode(wps);
      const std::vector<ArmLengths> back = problem->decode(x.data());
      for (int k = 0; k < 2; ++k)
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < 2; ++j) EXPECT_NEAR(back[k][i][j], wps[k][i][j], 1e-15);
      std::vector<double> c(rows), jac(rows * vars), cp(rows), cm(rows);
      for (int k = 0; k < 2; ++k) {
        problem->waypointConstraints(k, &x[vars * k], c.data(), jac.data());
        EXPECT_EQ(c[rows - 1] == -1.0, k == 0) << "only the last waypoint carries the direction";
        for (int v = 0; v < vars; ++v) {
          const double h = 1e-6;
          std::vector<double> xp = x, xm = x;
          xp[vars * k + v] += h;
          xm[vars * k + v] -= h;
          problem->waypointConstraints(k, &xp[vars * k], cp.data(), nullptr);
          problem->waypointConstraints(k, &xm[vars * k], cm.data(), nullptr);
          for (int r = 0; r < rows; ++r) {
            const double fd = (cp[r] - cm[r]) / (2 * h);
            EXPECT_NEAR(jac[vars * r + v], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "row " << r << " column " << v;
          }
        }
      }
      std::vector<double> grad(x.size());
      problem->objective(x.data(), grad.data());
      for (size_t v = 0; v < x.size(); ++v) {
        std::vector<double> xp = x, xm = x;
        xp[v] += 1e-6;
        xm[v] -= 1e-6;
        const double fd = (problem->objective(xp.data(), nullptr) - problem->objective(xm.data(), nullptr)) / 2e-6;
        EXPECT_NEAR(grad[v], fd, 1e-6) << "objective column " << v;
      }
    }
}

// Each section's rows use its own ellipse and its own actuator range: on the boundary of section i's ellipse its
// row is the margin (g >= 1e-3 f), at the top of its range its range row is zero.
TEST(RefineSectionsTest, EllipseAndRangeRowsAreEachSections) {
  const int n = 4;
  const RobotDescription robot = mixedRobot(n);
  const Discretization disc = mixedDiscretization(n, 0.02);
  const ObstacleList none;
  for (int i = 0; i < n; ++i) {
    ArmLengths on_ellipse(n, {0.0, 0.0}), at_top(n, {0.0, 0.0});
    const Ellipse& e = robot.sections[i].ellipse;
    on_ellipse[i] = {std::sqrt(-e.f / e.a), 0.0};  // g(l1, 0) = a l1^2 + f = 0
    at_top[i] = {0.0, disc.sections[i].length_max};
    const auto problem = makePathProblem(
        boxedSpec(robot, disc, ArmLengths(n, {0.0, 0.0}), {on_ellipse, at_top}, Metric::Actuator, &none));
    std::vector<double> x = problem->encode({on_ellipse, at_top});
    std::vector<double> c(problem->rowsPerWaypoint());
    problem->waypointConstraints(0, &x[0], c.data(), nullptr);
    for (int s = 0; s < n; ++s)
      if (s == i)
        EXPECT_NEAR(c[6 + s], 1e-3, 1e-9) << "section " << i << " on its ellipse";
      else
        EXPECT_NEAR(c[6 + s], -1.0 + 1e-3, 1e-9) << "section " << s << " straight, deep inside its ellipse";
    problem->waypointConstraints(1, &x[problem->varsPerWaypoint()], c.data(), nullptr);
    const int range_row = 6 + n + 4 * i;
    EXPECT_NEAR(c[range_row + 2], 0.0, 1e-12) << "l2 of section " << i << " at the top of its range";
    EXPECT_NEAR(c[range_row + 3], -1.0, 1e-12) << "l2 of section " << i << " a range's width above its bottom";
  }
}

// ---- refined answers ----

// Every property docs/spec.md 10.2 asks of a refined answer, from its lengths: the start kept, each section in its
// ellipse and its range, the cost (recomputed) at most the seed's, tips in their cubes, the goal direction kept,
// and (with obstacles) every motion clear under dense sampling.
void checkRefined(const RefineRequest& rq, const RefineResult& r, const std::vector<Sphere>& spheres = {},
                  double arm_radius = 0) {
  const RobotDescription& robot = rq.validity->robot();
  const Discretization& disc = rq.disc;
  const int n = robot.sectionCount();
  ASSERT_GE(r.waypoints.size(), 2u);
  EXPECT_EQ(r.waypoints.front(), rq.seed.front()) << "starts at the start configuration";
  const double cost = referenceCost(r.waypoints, robot, rq.metric);
  EXPECT_NEAR(cost, r.cost, 1e-9);
  EXPECT_LE(cost, referenceCost(rq.seed, robot, rq.metric) + 1e-12) << "costs more than its seed";
  auto inCube = [&](const ArmLengths& l, const CubeKey& c) {
    const Eigen::Vector3d tip = referenceTipOfLengths(l, robot).block<3, 1>(0, 3);
    const Eigen::Vector3d lo(c.x * disc.cube_size, c.y * disc.cube_size, c.z * disc.cube_size);
    return ((tip - lo).array() >= -1e-9).all() && ((tip - lo).array() <= disc.cube_size + 1e-9).all();
  };
  EXPECT_TRUE(inCube(r.waypoints.back(), rq.cube_path.back())) << "ends in the goal cube";
  if (rq.mode == RefineMode::Cubes) {
    EXPECT_EQ(r.waypoints.size(), rq.seed.size());
    for (size_t k = 0; k < r.waypoints.size() && k < rq.cube_path.size(); ++k)
      EXPECT_TRUE(inCube(r.waypoints[k], rq.cube_path[k])) << "waypoint " << k << " outside its cube";
  }
  for (size_t k = 0; k < r.waypoints.size(); ++k) {
    ASSERT_EQ(r.waypoints[k].size(), n);
    for (int i = 0; i < n; ++i) {
      const double l1 = r.waypoints[k][i][0], l2 = r.waypoints[k][i][1];
      const SectionSampling& s = disc.sections[i];
      EXPECT_GE(robot.sections[i].ellipse(l1, l2), 0.0)
          << "waypoint " << k << " section " << i << " outside its ellipse";
      EXPECT_TRUE(l1 >= s.length_min && l1 <= s.length_max && l2 >= s.length_min && l2 <= s.length_max)
          << "waypoint " << k << " section " << i << " outside its range";
    }
  }
  if (rq.end_direction) {
    const Eigen::Vector3d t = referenceTipOfLengths(r.waypoints.back(), robot).block<3, 1>(0, 2);
    EXPECT_GE(t.dot(rq.end_direction->unit), rq.end_direction->cos_tolerance) << "ends outside the goal direction";
  }
  for (size_t k = 1; k < r.waypoints.size() && !spheres.empty(); ++k) {
    double clearance = 1e300;
    for (int s = 0; s <= 100; ++s) {
      for (const Eigen::Vector3d& p :
           referenceBackbone(lengthsAlong(r.waypoints[k - 1], r.waypoints[k], s, 100), robot, 100))
        for (const Sphere& sp : spheres)
          clearance = std::min(clearance, (p - sp.center()).norm() - sp.radius() - arm_radius);
    }
    EXPECT_GT(clearance, 0.0) << "motion " << k - 1 << " -> " << k << " touches the obstacle";
  }
}

// Refinement of a jittered straight path between two valid configurations, for every section count.
TEST(RefineSectionsTest, RefinedSyntheticPathsKeepEveryConstraintForEverySectionCount) {
  std::mt19937_64 rng(8);
  for (int n = 1; n <= kMaxSections; ++n) {
    const RobotDescription robot = mixedRobot(n);
    const Discretization disc = mixedDiscretization(n, 0.02);
    int improved = 0, runs = 0;
    for (int trial = 0; trial < 12; ++trial) {
      SCOPED_TRACE(std::to_string(n) + " sections, trial " + std::to_string(trial));
      const ArmLengths a = randomValid(robot, disc, rng), b = randomValid(robot, disc, rng);
      std::vector<ArmLengths> seed;
      const int steps = 6;
      for (int s = 0; s <= steps; ++s) {
        ArmLengths l(n);
        for (int i = 0; i < n; ++i) {
          for (int j = 0; j < 2; ++j) l[i][j] = a[i][j] + (b[i][j] - a[i][j]) * s / steps;
          if (s == 0 || s == steps) continue;  // a detour the refinement can take out
          const std::array<double, 2> jitter = {l[i][0] + uniform(rng, -0.006, 0.006),
                                                l[i][1] + uniform(rng, -0.006, 0.006)};
          const SectionSampling& r = disc.sections[i];
          if (robot.sections[i].ellipse(jitter[0], jitter[1]) >= 0 && std::min(jitter[0], jitter[1]) >= r.length_min &&
              std::max(jitter[0], jitter[1]) <= r.length_max)
            l[i] = jitter;
        }
        seed.push_back(l);
      }
      const ObstacleList obstacles;
      ValidityChecker validity(robot, disc, obstacles, 0.0);
      RefineRequest rq;
      rq.validity = &validity;
      rq.disc = disc;
      rq.metric = trial % 2 ? Metric::Actuator : Metric::Angles;
      rq.mode = trial % 4 < 2 ? RefineMode::Cubes : RefineMode::Free;
      rq.seed = seed;
      for (const ArmLengths& l : seed) rq.cube_path.push_back(cubeOf(forwardKinematics(l, robot).tip, disc.cube_size));
      if (trial % 3 == 0) {
        const Eigen::Vector3d t = referenceTipOfLengths(seed.back(), robot).block<3, 1>(0, 2);
        rq.end_direction = makeTipDirection(t + 0.1 * t.unitOrthogonal(), 15.0);
      }
      const RefineResult r = refinePath(rq);
      checkRefined(rq, r);
      ++runs;
      improved += r.improved && r.cost < 0.95 * r.seed_cost;
    }
    EXPECT_GE(improved, runs * 3 / 4) << n << " sections: improved " << improved << " of " << runs;
  }
}

// A small roadmap of n mixed sections, its planner's exact answers as seeds.
class RefineSectionsRoadmapTest : public ::testing::TestWithParam<int> {
 protected:
  roadmap::testing::SmallRoadmap& fixture() const {
    const int n = GetParam();
    return roadmap::testing::smallRoadmapOf(mixedRobot(n),
                                            n == 2 ? mixedDiscretization(2, 0.02, 8) : mixedDiscretization(n, 0.03));
  }
};

TEST_P(RefineSectionsRoadmapTest, RefinedAnswersKeepEveryConstraintAndNeverCostMore) {
  const auto& f = fixture();
  const Roadmap& rm = *f.rm;
  ASSERT_EQ(rm.robot().sectionCount(), GetParam());
  std::mt19937_64 rng(9);
  for (Metric metric : {Metric::Angles, Metric::Actuator})
    for (RefineMode mode : {RefineMode::Cubes, RefineMode::Free}) {
      int improved = 0, answered = 0;
      for (int trial = 0; trial < 10; ++trial) {
        PlanQuery q;
        q.start_id = static_cast<uint32_t>(rng() % rm.configurationCount());
        q.goal_point = rm.tip(static_cast<uint32_t>(rng() % rm.configurationCount()));
        q.options.metric = metric;
        SCOPED_TRACE(std::string(refineModeName(mode)) + " " + metricName(metric) + " trial " + std::to_string(trial));
        const PlanResult none = f.planner.plan(q);
        if (none.status != PlanStatus::Ok || none.path.size() < 3) continue;
        const ValidityChecker validity = f.planner.validityOf(q, Deadline());
        RefineRequest rq;
        rq.validity = &validity;
        rq.disc = rm.record().disc;
        rq.metric = metric;
        rq.mode = mode;
        for (const Waypoint& w : none.path.waypoints) rq.seed.push_back(w.lengths);
        rq.cube_path = none.cube_path;
        const RefineResult r = refinePath(rq);
        checkRefined(rq, r);
        ++answered;
        improved += r.improved && r.cost < 0.95 * none.cost;
      }
      EXPECT_GE(answered, 5);
      EXPECT_GE(improved, answered / 2) << refineModeName(mode) << " improved " << improved << " of " << answered;
    }
}

TEST_P(RefineSectionsRoadmapTest, RefinedMotionsStayClearOfAnObstacle) {
  const auto& f = fixture();
  const Roadmap& rm = *f.rm;
  std::mt19937_64 rng(10);
  const double arm_radius = 0.003;
  int checked = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const uint32_t start = static_cast<uint32_t>(rng() % rm.configurationCount());
    const uint32_t goal = static_cast<uint32_t>(rng() % rm.configurationCount());
    const Eigen::Vector3d a = rm.tip(start), b = rm.tip(goal);
    const std::vector<Sphere> spheres{Sphere(0.5 * (a + b) + Eigen::Vector3d(0.0, 0.0, 0.01), 0.02)};
    PlanQuery q;
    q.start_id = start;
    q.goal_point = b;
    q.options.arm_radius = arm_radius;
    q.obstacles.push_back(std::make_shared<Sphere>(spheres[0]));
    const PlanResult none = f.planner.plan(q);
    if (none.status != PlanStatus::Ok || none.path.size() < 3) continue;
    const ValidityChecker validity = f.planner.validityOf(q, Deadline());
    for (RefineMode mode : {RefineMode::Cubes, RefineMode::Free}) {
      SCOPED_TRACE(std::string(refineModeName(mode)) + " trial " + std::to_string(trial));
      RefineRequest rq;
      rq.validity = &validity;
      rq.disc = rm.record().disc;
      rq.mode = mode;
      for (const Waypoint& w : none.path.waypoints) rq.seed.push_back(w.lengths);
      rq.cube_path = none.cube_path;
      checkRefined(rq, refinePath(rq), spheres, arm_radius);
      ++checked;
    }
  }
  EXPECT_GE(checked, 6);
}

INSTANTIATE_TEST_SUITE_P(TwoAndFourSections, RefineSectionsRoadmapTest, ::testing::Values(2, 4),
                         [](const ::testing::TestParamInfo<int>& p) { return std::to_string(p.param) + "Sections"; });

}  // namespace
