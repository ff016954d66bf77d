// The pipeline's whole answer (answerPlan, answerIk) on a small roadmap: the same path as the stages it
// runs called one by one, and the trajectory step's refusals (the answer's point limit, a batch's budget).
#include <gtest/gtest.h>

#include <random>

#include "roadmap/pipeline/plan_answer.h"
#include "small_roadmap.h"

using namespace roadmap;

namespace {

class PlanAnswerTest : public roadmap::testing::SmallRoadmapTest<> {
 protected:
  PlanQuery randomQuery(std::mt19937_64& rng, bool sphere) {
    std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(rm().configurationCount() - 1));
    PlanQuery q;
    q.start_id = id(rng);
    q.goal_point = rm().tip(id(rng));
    if (sphere) q.obstacles.push_back(std::make_shared<Sphere>((rm().tip(*q.start_id) + q.goal_point) / 2, 0.02));
    q.options.timeout_ms = 0;
    return q;
  }
  static TrajectoryLimits slow(double dt) {
    TrajectoryLimits l;
    l.max_velocity = {0.01};
    l.max_acceleration = {0.05};
    l.dt = dt;
    return l;
  }
};

std::vector<ArmLengths> lengthsOf(const Path& p) {
  std::vector<ArmLengths> out;
  for (const Waypoint& w : p.waypoints) out.push_back(w.lengths);
  return out;
}

}  // namespace

TEST_F(PlanAnswerTest, SamePathAsTheStagesCalledOneByOne) {
  std::mt19937_64 rng(5);
  int ok = 0;
  for (int i = 0; i < 12; ++i) {
    const PlanQuery q = randomQuery(rng, i % 2 == 1);
    AnswerOptions cubes;
    cubes.refine = RefineMode::Cubes;
    const PlanAnswer a = answerPlan(planner(), q, cubes, PlanBounds());
    const PlanResult exact = planner().plan(q, Deadline());
    ASSERT_EQ(a.result.status, exact.status);
    const PortfolioAnswer f = planPortfolio(planner(), q, Deadline());
    const PlanAnswer d = answerPlan(planner(), q, AnswerOptions(), PlanBounds());
    ASSERT_EQ(d.result.status, f.result.status);
    if (exact.status != PlanStatus::Ok) continue;
    ++ok;
    const RefinedPath r = refineAnswer(planner(), q, exact, RefineMode::Cubes, Deadline());
    EXPECT_EQ(lengthsOf(a.answered), r.waypoints);
    EXPECT_EQ(a.refined->cost, r.cost);
    EXPECT_TRUE(a.optimal);
    EXPECT_FALSE(a.portfolio);
    EXPECT_EQ(lengthsOf(d.answered), f.path.waypoints);
    EXPECT_EQ(d.optimal, f.optimal);
    ASSERT_TRUE(d.portfolio);
    EXPECT_EQ(d.portfolio->stage, f.stage);
    EXPECT_FALSE(a.trajectory.trajectory || a.trajectory.refusal);  // not asked for
  }
  EXPECT_GE(ok, 6);
}

TEST_F(PlanAnswerTest, TrajectoryOverTheAnswersLimitIsRefusedFromItsLowerBound) {
  std::mt19937_64 rng(9);
  PlanQuery q = randomQuery(rng, false);
  AnswerOptions o;
  o.trajectory = slow(0.01);
  o.max_trajectory_points = 100000;
  const PlanAnswer full = answerPlan(planner(), q, o, PlanBounds());
  ASSERT_EQ(full.result.status, PlanStatus::Ok);
  ASSERT_TRUE(full.trajectory.trajectory);
  const size_t samples = full.trajectory.trajectory->samples.size();
  ASSERT_GT(samples, 2u);
  o.max_trajectory_points = 2;
  const PlanAnswer refused = answerPlan(planner(), q, o, PlanBounds());
  ASSERT_TRUE(refused.trajectory.refusal);
  EXPECT_FALSE(refused.trajectory.trajectory);
  EXPECT_EQ(refused.trajectory.refusal->kind, TrajectoryRefusal::Kind::TooManyPoints);
  EXPECT_TRUE(refused.trajectory.refusal->at_least);
  EXPECT_GT(refused.trajectory.refusal->points, 2u);
  EXPECT_LE(refused.trajectory.refusal->points, samples);
  EXPECT_EQ(lengthsOf(refused.answered), lengthsOf(full.answered));  // the path is answered all the same
}

TEST_F(PlanAnswerTest, BatchBudgetGivesItsPointsOnlyToTrajectoriesAnswered) {
  std::mt19937_64 rng(13);
  PlanQuery q = randomQuery(rng, true);
  AnswerOptions o;
  o.trajectory = slow(0.01);
  o.max_trajectory_points = 100000;
  TrajectoryPointBudget small(3);
  const PlanAnswer refused = answerPlan(planner(), q, o, PlanBounds{Deadline(), &small});
  ASSERT_EQ(refused.result.status, PlanStatus::Ok);
  ASSERT_TRUE(refused.trajectory.refusal);
  EXPECT_EQ(refused.trajectory.refusal->kind, TrajectoryRefusal::Kind::OverBudget);
  EXPECT_EQ(refused.trajectory.refusal->budget_left, 3u);
  EXPECT_EQ(refused.trajectory.refusal->budget_limit, 3u);
  EXPECT_EQ(small.left(), 3u);
  TrajectoryPointBudget large(100000);
  const PlanAnswer answered = answerPlan(planner(), q, o, PlanBounds{Deadline(), &large});
  ASSERT_TRUE(answered.trajectory.trajectory);
  EXPECT_EQ(large.left(), 100000u - answered.trajectory.trajectory->samples.size());
}

TEST_F(PlanAnswerTest, IkAnswerIsTheBaselineRunWithItsTrajectory) {
  std::mt19937_64 rng(17);
  PlanQuery q = randomQuery(rng, false);
  AnswerOptions o;
  o.ik_max_iterations = 200;
  o.trajectory = slow(0.05);
  const IkAnswer a = answerIk(planner(), q, o, PlanBounds());
  const ObstacleList none;
  IkOptions io;
  io.max_iterations = 200;
  const IkResult k = runIkBaseline(ValidityChecker(rm().robot(), rm().record().disc, none, 0.0), rm().record().disc,
                                   rm().lengths(*q.start_id), q.goal_point, q.options.metric, io);
  EXPECT_EQ(a.result.status, k.status);
  EXPECT_EQ(a.result.iterations, k.iterations);
  EXPECT_EQ(lengthsOf(a.result.path), lengthsOf(k.path));
  ASSERT_FALSE(k.path.empty());
  ASSERT_TRUE(a.trajectory.trajectory);
  EXPECT_EQ(a.trajectory.trajectory->samples.back().lengths, distinctWaypoints(lengthsOf(k.path)).back());
}
