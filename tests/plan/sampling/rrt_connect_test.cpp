// The sampling stage (RRT-Connect over the roadmap's configurations) on a small roadmap among spheres:
// every answer starts at the start, ends at a free configuration of the goal cube, keeps the actuator
// limits and is clear under dense sampling; its cost is the reference weights' sum; it stays within its
// work budget, answers the same twice, and finds a path on most queries that have one and where the
// direct motion is blocked.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "roadmap/core/tip_direction.h"
#include "roadmap/motion/motion_check.h"
#include "roadmap/sampling/rrt_connect.h"
#include "small_roadmap.h"

using namespace roadmap;

namespace {

class RrtConnectTest : public roadmap::testing::SmallRoadmapTest<> {
 protected:
  bool posesClear(const ArmLengths& a, const ArmLengths& b, const ObstacleList& obs) {
    for (int k = 0; k <= 400; ++k)
      if (inCollision(forwardKinematics(interpolateLengths(a, b, k / 400.0), rm().robot()), rm().robot(), obs, 0.0))
        return false;
    return true;
  }
};

}  // namespace

TEST_F(RrtConnectTest, CertifiedPathsToTheGoalCubeWithinTheBudgetAndTheSameTwice) {
  std::mt19937_64 rng(91);
  std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(rm().configurationCount() - 1));
  std::uniform_real_distribution<double> radius(0.04, 0.15), unit(0, 1);
  int blocked = 0, found_where_exact = 0, exact_ok = 0, directed = 0, failed = 0;
  for (int i = 0; i < 600 && blocked < 40; ++i) {
    PlanQuery q;
    q.start_id = id(rng);
    const uint32_t goal = id(rng);
    q.goal_point = rm().tip(goal);
    const Eigen::Vector3d start_tip = rm().tip(*q.start_id);
    // Spheres between the start's tip and the goal: the direct motion often passes through one.
    for (int k = 0; k < 1 + i % 3; ++k)
      q.obstacles.push_back(
          std::make_shared<Sphere>(start_tip + (0.3 + 0.4 * unit(rng)) * (q.goal_point - start_tip), radius(rng)));
    q.options.metric = i % 2 ? Metric::Angles : Metric::Actuator;
    q.options.timeout_ms = 0;
    if (i % 4 == 3) q.goal_direction = makeTipDirection(tipTangentOf(rm().lengths(goal), rm().robot()), 30.0);
    const ArmLengths start = rm().lengths(*q.start_id);
    if (inCollision(forwardKinematics(start, rm().robot()), rm().robot(), q.obstacles, 0.0)) continue;
    const CubeKey goal_cube = cubeOf(q.goal_point, rm().cubeSize());
    if (goal_cube == cubeOf(start_tip, rm().cubeSize())) continue;
    if (planner().planDirect(q, Deadline(), 4).status == PlanStatus::Ok) continue;  // not blocked
    ++blocked;
    SCOPED_TRACE("query " + std::to_string(i));
    const ValidityChecker validity = planner().validityOf(q, Deadline());
    SamplingOptions options;
    options.max_checks = 300;
    const PlanResult r = planSampled(planner(), q, validity, options);
    EXPECT_LE(r.stats.edges_checked, options.max_checks);
    const PlanResult again = planSampled(planner(), q, validity, options);
    ASSERT_EQ(again.status, r.status);
    const PlanResult exact = planner().plan(q);
    exact_ok += exact.status == PlanStatus::Ok;
    if (r.status != PlanStatus::Ok) {
      EXPECT_EQ(r.status, PlanStatus::Failed) << r.detail;
      ++failed;
      continue;
    }
    found_where_exact += exact.status == PlanStatus::Ok;
    const std::vector<Waypoint>& w = r.path.waypoints;
    ASSERT_EQ(again.path.waypoints.size(), w.size());
    ASSERT_GE(w.size(), 2u);
    EXPECT_EQ(w.front().lengths, start);
    EXPECT_EQ(w.front().id, q.start_id);
    ASSERT_TRUE(w.back().id.has_value());
    EXPECT_EQ(cubeOf(rm().tip(*w.back().id), rm().cubeSize()), goal_cube);
    if (q.goal_direction) {
      EXPECT_TRUE(q.goal_direction->accepts(tipTangentOf(w.back().lengths, rm().robot())));
      ++directed;
    }
    ASSERT_EQ(r.cube_path.size(), w.size());
    EXPECT_EQ(r.cube_path.back(), goal_cube);
    const ValidityChecker limits(rm().robot(), rm().record().disc, {}, 0.0);
    double cost = 0;
    for (size_t k = 0; k < w.size(); ++k) {
      EXPECT_EQ(again.path.waypoints[k].lengths, w[k].lengths);
      EXPECT_TRUE(limits.withinActuatorLimits(w[k].lengths));
      if (w[k].id) {
        EXPECT_EQ(rm().lengths(*w[k].id), w[k].lengths);
      }
      if (k == 0) continue;
      cost += roadmap::testing::referenceWeight(w[k - 1].lengths, w[k].lengths, q.options.metric,
                                                rm().robot().sections[0].r);
      EXPECT_TRUE(posesClear(w[k - 1].lengths, w[k].lengths, q.obstacles)) << "motion " << k;
    }
    EXPECT_NEAR(r.cost, cost, 1e-9);
  }
  std::cout << blocked << " blocked, " << exact_ok << " with a layered path, " << found_where_exact
            << " of them sampled, " << failed << " failed, " << directed << " with a direction\n";
  EXPECT_GE(blocked, 20) << "the spheres must block the direct motion of many queries";
  EXPECT_GE(found_where_exact, exact_ok * 6 / 10) << failed << " failed";
  EXPECT_GT(directed, 0);
}

// Past the deadline the stage stops with Timeout; with every configuration of the goal cube inside an obstacle
// it fails, naming the goal; from a start inside one it fails, naming the start.
TEST_F(RrtConnectTest, TimeoutBlockedGoalAndBlockedStart) {
  std::mt19937_64 rng(92);
  std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(rm().configurationCount() - 1));
  PlanQuery q;
  q.goal_point = rm().tip(id(rng));
  const CubeKey goal_cube = cubeOf(q.goal_point, rm().cubeSize());
  // A ball holding the whole goal cube: every configuration with its tip there touches it.
  q.obstacles = {std::make_shared<Sphere>(cubeCenter(goal_cube, rm().cubeSize()), 0.9 * rm().cubeSize())};
  do {
    q.start_id = id(rng);
  } while (inCollision(rm().pose(*q.start_id), rm().robot(), q.obstacles, 0.0));
  const ValidityChecker late = planner().validityOf(q, Deadline(Deadline::Clock::now() - std::chrono::seconds(1)));
  EXPECT_EQ(planSampled(planner(), q, late).status, PlanStatus::Timeout);
  const PlanResult blocked_goal = planSampled(planner(), q, planner().validityOf(q, Deadline()));
  EXPECT_EQ(blocked_goal.status, PlanStatus::Failed);
  EXPECT_NE(blocked_goal.detail.find("goal"), std::string::npos) << blocked_goal.detail;
  q.obstacles = {std::make_shared<Sphere>(rm().tip(*q.start_id), 0.02)};
  const PlanResult blocked_start = planSampled(planner(), q, planner().validityOf(q, Deadline()));
  EXPECT_EQ(blocked_start.status, PlanStatus::Failed);
  EXPECT_NE(blocked_start.detail.find("start"), std::string::npos) << blocked_start.detail;
}
