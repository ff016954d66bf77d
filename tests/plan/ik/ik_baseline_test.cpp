// The IK baseline (runIkBaseline) on a small roadmap against independent references: forward kinematics,
// the tip tangent by the spec's formula and clearances by dense sampling.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "arm_references.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/ik/ik_baseline.h"
#include "small_roadmap.h"

using namespace roadmap;
using roadmap::testing::referenceAngleDeg;
using roadmap::testing::referenceTangent;
using roadmap::testing::sampledClearance;

namespace {

class IkBaselineTest : public roadmap::testing::SmallRoadmapTest<> {};

}  // namespace

TEST_F(IkBaselineTest, IkBaselineReachesNearbyGoalsAndStaysOnTheRobot) {
  std::mt19937_64 rng(77);
  std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(rm().configurationCount() - 1));
  const RobotDescription& robot = rm().robot();
  const Discretization& disc = rm().record().disc;
  int successes = 0;
  for (int i = 0; i < 40; ++i) {
    uint32_t a = id(rng);
    ArmLengths start = rm().lengths(a);
    ArmLengths near = start;
    for (auto& s : near) {
      s[0] *= 0.9;
      s[1] *= 0.9;
    }
    Eigen::Vector3d goal = i % 2 ? forwardKinematics(near, robot).tip : rm().tip(id(rng));
    const ObstacleList none;
    IkResult r = runIkBaseline(ValidityChecker(robot, disc, none, 0.0), disc, start, goal, Metric::Angles, IkOptions{});
    ASSERT_FALSE(r.path.empty());
    EXPECT_EQ(r.path.waypoints.front().lengths, start);
    for (const Waypoint& w : r.path.waypoints) {
      EXPECT_FALSE(w.id);  // iterates are not roadmap configurations
      for (const auto& s : w.lengths) {
        ASSERT_GE(robot.sections[0].ellipse(s[0], s[1]), -1e-12);
        for (double v : s) {
          ASSERT_GE(v, disc.sections[0].length_min - 1e-15);
          ASSERT_LE(v, disc.sections[0].length_max + 1e-15);
        }
      }
    }
    double err = (forwardKinematics(r.path.waypoints.back().lengths, robot).tip - goal).norm();
    EXPECT_NEAR(err, r.final_error, 1e-12);
    if (r.status == PlanStatus::Ok) {
      ++successes;
      EXPECT_LE(err, disc.cube_size * std::sqrt(3.0));
      EXPECT_EQ(r.reason, PlanReason::None);
    } else {
      EXPECT_EQ(r.status, PlanStatus::Failed);
      EXPECT_TRUE(r.reason == PlanReason::LocalMinimum || r.reason == PlanReason::IterationLimit)
          << reasonName(r.reason);
    }
    if (i % 2) {
      EXPECT_EQ(r.status, PlanStatus::Ok) << "a goal 10% away in length space is within reach";
    }
  }
  EXPECT_GE(successes, 20);
}

// With a goal direction the baseline succeeds only within the tolerance and says direction_missed when the
// tip reached the goal pointing elsewhere.
TEST_F(IkBaselineTest, IkBaselineKeepsTheDirectionOrSaysItMissed) {
  std::mt19937_64 rng(79);
  std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(rm().configurationCount() - 1));
  const RobotDescription& robot = rm().robot();
  const Discretization& disc = rm().record().disc;
  int reached = 0, missed = 0;
  for (int i = 0; i < 40; ++i) {
    ArmLengths start = rm().lengths(id(rng)), near = start;
    for (auto& s : near) {
      s[0] *= 0.8;
      s[1] *= 0.8;
    }
    const Eigen::Vector3d goal = forwardKinematics(near, robot).tip;
    // Even queries: the direction the near configuration has; odd: its opposite (usually out of reach).
    const Eigen::Vector3d t = referenceTangent(near, robot);
    IkOptions opt;
    opt.direction = makeTipDirection(i % 2 ? Eigen::Vector3d(-t) : t, 10.0);
    const ObstacleList none;
    IkResult r = runIkBaseline(ValidityChecker(robot, disc, none, 0.0), disc, start, goal, Metric::Angles, opt);
    const Eigen::Vector3d last = referenceTangent(r.path.waypoints.back().lengths, robot);
    const double err = (forwardKinematics(r.path.waypoints.back().lengths, robot).tip - goal).norm();
    if (r.status == PlanStatus::Ok) {
      ++reached;
      EXPECT_LE(referenceAngleDeg(last, opt.direction->unit), 10.0);
      EXPECT_LE(err, disc.cube_size * std::sqrt(3.0));
    } else {
      EXPECT_EQ(r.status, PlanStatus::Failed);
      const bool off = referenceAngleDeg(last, opt.direction->unit) > 10.0 + 1e-9;
      if (err <= disc.cube_size * std::sqrt(3.0) && off) {
        EXPECT_EQ(r.reason, PlanReason::DirectionMissed) << "the tip reached the goal pointing elsewhere";
      }
      if (r.reason == PlanReason::DirectionMissed) {
        EXPECT_GT(referenceAngleDeg(last, opt.direction->unit), 10.0 - 1e-9);
        EXPECT_LE(err, disc.cube_size * std::sqrt(3.0));
        ++missed;
      }
    }
  }
  EXPECT_GE(reached, 10);
  std::printf("IK with a direction: %d reached, %d direction_missed\n", reached, missed);
}

TEST_F(IkBaselineTest, IkBaselineReportsCollisionsHonestly) {
  std::mt19937_64 rng(78);
  int successes = 0, collisions = 0;
  std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(rm().configurationCount() - 1));
  const RobotDescription& robot = rm().robot();
  for (int i = 0; i < 60; ++i) {
    uint32_t a = id(rng);
    // Every kind through the same interface: sphere, box, capsule, points.
    Eigen::Vector3d c = rm().tip(id(rng));
    std::vector<Eigen::Vector3d> cloud;
    for (int k = 0; k < 300; ++k) cloud.push_back(c + 0.08 * Eigen::Vector3d::Unit(k % 3) * std::cos(k));
    std::shared_ptr<const Obstacle> kinds[] = {std::make_shared<Sphere>(c, 0.08),
                                               std::make_shared<Box>(c, Eigen::Vector3d(0.06, 0.04, 0.08)),
                                               std::make_shared<Capsule>(c, c + Eigen::Vector3d(0.05, 0.05, 0), 0.05),
                                               std::make_shared<PointCloud>(cloud, 0.01)};
    ObstacleList obs = {kinds[i % 4]};
    IkResult r = runIkBaseline(ValidityChecker(robot, rm().record().disc, obs, 0.0), rm().record().disc,
                               rm().lengths(a), rm().tip(id(rng)), Metric::Angles, IkOptions{});
    // Every waypoint and every motion between consecutive ones, by sampling.
    bool clear = true;
    for (size_t k = 0; k < r.path.size(); ++k) {
      const ArmLengths& b = r.path.waypoints[k].lengths;
      const ArmLengths& a = r.path.waypoints[k > 0 ? k - 1 : 0].lengths;
      for (int t = 0; t <= (k > 0 ? 20 : 0); ++t) {
        const ArmLengths l = roadmap::testing::lengthsAlong(a, b, t, 20);
        clear = clear && sampledClearance(forwardKinematics(l, robot), robot, *obs[0], 500) > 0.0;
      }
    }
    if (r.status == PlanStatus::Ok) {
      ++successes;
      EXPECT_TRUE(clear) << "a success never passes through an obstacle";
      EXPECT_GT(r.min_clearance, 0.0);
    } else if (!clear) {
      ++collisions;
      EXPECT_EQ(r.reason, PlanReason::Collision) << "a motion through an obstacle is reported as a collision";
    }
  }
  // Both verdicts occur among these cases, so both checks above have run.
  EXPECT_GE(successes, 3);
  EXPECT_GE(collisions, 1);
}

TEST_F(IkBaselineTest, IkVerdictCoversTheMotionBetweenIterates) {
  // Wide steps, and a small sphere on the tip midway through the widest one: every iterate is free, the
  // motion is not. Without penalty the obstacle does not change the iterates.
  const RobotDescription& robot = rm().robot();
  Discretization disc = rm().record().disc;
  ArmLengths start{{0.03, 0.0}, {0.02, -0.01}, {0, 0}}, other{{-0.03, 0.0}, {0, 0.02}, {0.01, 0}};
  Eigen::Vector3d goal = forwardKinematics(other, robot).tip;
  IkOptions opt;
  opt.max_step = 0.03;
  opt.penalty_weight = 0;
  const ObstacleList none;
  IkResult clear = runIkBaseline(ValidityChecker(robot, disc, none, 0.0), disc, start, goal, Metric::Angles, opt);
  ASSERT_EQ(clear.status, PlanStatus::Ok) << reasonName(clear.reason);
  const std::vector<Waypoint>& it = clear.path.waypoints;
  double widest = 0;
  Eigen::Vector3d centre;
  for (size_t k = 1; k < it.size(); ++k) {
    ArmLengths m(3);
    for (int s = 0; s < 3; ++s)
      for (int c = 0; c < 2; ++c) m[s][c] = 0.5 * (it[k - 1].lengths[s][c] + it[k].lengths[s][c]);
    Eigen::Vector3d tip = forwardKinematics(m, robot).tip;
    double gap = std::min((tip - forwardKinematics(it[k - 1].lengths, robot).tip).norm(),
                          (tip - forwardKinematics(it[k].lengths, robot).tip).norm());
    if (gap > widest) {
      widest = gap;
      centre = tip;
    }
  }
  ObstacleList obs = {std::make_shared<Sphere>(centre, 0.002)};
  IkResult blocked = runIkBaseline(ValidityChecker(robot, disc, obs, 0.0), disc, start, goal, Metric::Angles, opt);
  ASSERT_EQ(blocked.path.size(), clear.path.size());
  for (const Waypoint& w : blocked.path.waypoints)
    ASSERT_FALSE(inCollision(forwardKinematics(w.lengths, robot), robot, obs, 0.0));
  EXPECT_EQ(blocked.status, PlanStatus::Failed);
  EXPECT_EQ(blocked.reason, PlanReason::Collision);
  EXPECT_LE(blocked.min_clearance, 0.0);
}
