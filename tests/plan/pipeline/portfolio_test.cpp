// The default answer (docs/spec.md 12.6) on a small roadmap: the direct stage against a brute force over
// the goal cube's configurations, and the whole portfolio against the exact planner (complete, never
// more than the margin above the exact layered cost, certified by dense sampling, deterministic).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "roadmap/core/tip_direction.h"
#include "roadmap/motion/motion_check.h"
#include "roadmap/pipeline/portfolio_plan.h"
#include "small_roadmap.h"

using namespace roadmap;

namespace {

class PortfolioTest : public roadmap::testing::SmallRoadmapTest<> {
 protected:
  PlanQuery randomQuery(std::mt19937_64& rng, int spheres) {
    std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(rm().configurationCount() - 1));
    std::uniform_real_distribution<double> radius(0.03, 0.2), unit(0, 1);
    PlanQuery q;
    q.start_id = id(rng);
    q.goal_point = rm().tip(id(rng));
    for (int k = 0; k < spheres; ++k) q.obstacles.push_back(std::make_shared<Sphere>(rm().tip(id(rng)), radius(rng)));
    q.options.metric = unit(rng) < 0.5 ? Metric::Angles : Metric::Actuator;
    q.options.timeout_ms = 0;
    return q;
  }
  double weight(const ArmLengths& a, const ArmLengths& b, Metric m) {
    return roadmap::testing::referenceWeight(a, b, m, rm().robot().sections[0].r);
  }
  bool sampledClear(const ArmLengths& a, const ArmLengths& b, const ObstacleList& obs) {
    for (int k = 0; k <= 200; ++k)
      if (inCollision(forwardKinematics(interpolateLengths(a, b, k / 200.0), rm().robot()), rm().robot(), obs, 0.0))
        return false;
    return true;
  }
};

}  // namespace

// planDirect: the cheapest free configuration of the goal cube whose direct motion is certified clear;
// its lower bound the cheapest free one; a brute force over the cube, weights from the lengths.
TEST_F(PortfolioTest, DirectStageMatchesBruteForce) {
  std::mt19937_64 rng(71);
  int ok = 0, rejected_first = 0, gave_up = 0;
  for (int i = 0; i < 150; ++i) {
    PlanQuery q = randomQuery(rng, i % 4);
    const CubeKey qs = cubeOf(rm().tip(*q.start_id), rm().cubeSize()), qt = cubeOf(q.goal_point, rm().cubeSize());
    if (qs == qt) continue;
    SCOPED_TRACE("query " + std::to_string(i));
    const ArmLengths start = rm().lengths(*q.start_id);
    if (inCollision(forwardKinematics(start, rm().robot()), rm().robot(), q.obstacles, 0.0)) continue;
    std::vector<std::pair<double, uint32_t>> goal;  // (weight, id) of the goal cube's free configurations
    for (uint32_t id : rm().configsIn(qt))
      if (!inCollision(forwardKinematics(rm().lengths(id), rm().robot()), rm().robot(), q.obstacles, 0.0))
        goal.push_back({weight(start, rm().lengths(id), q.options.metric), id});
    std::sort(goal.begin(), goal.end());
    int rejections = 0;
    std::optional<std::pair<double, uint32_t>> best;
    for (const auto& g : goal) {
      if (certifyMotion(start, rm().lengths(g.second), rm().robot(), q.obstacles, 0.0).clear) {
        best = g;
        break;
      }
      ++rejections;
    }
    PlanResult r = planner().planDirect(q, Deadline(), UINT64_MAX);
    if (goal.empty()) {
      EXPECT_EQ(r.status, PlanStatus::NoPath);
      continue;
    }
    EXPECT_NEAR(r.lower_bound, goal.front().first, 1e-9);
    if (!best) {
      EXPECT_EQ(r.status, PlanStatus::Failed) << r.detail;
      continue;
    }
    ASSERT_EQ(r.status, PlanStatus::Ok) << r.detail;
    ++ok;
    rejected_first += rejections > 0;
    EXPECT_NEAR(r.cost, best->first, 1e-9);
    ASSERT_EQ(r.path.size(), 2u);
    EXPECT_EQ(r.path.waypoints[0].id, q.start_id);
    EXPECT_NEAR(weight(start, r.path.waypoints[1].lengths, q.options.metric), best->first, 1e-9);
    EXPECT_TRUE(sampledClear(start, r.path.waypoints[1].lengths, q.obstacles));
    EXPECT_EQ(r.stats.edges_rejected, static_cast<uint64_t>(rejections));
    // With fewer rejections allowed than the brute force needed, the stage gives up.
    if (rejections > 1) {
      PlanResult capped = planner().planDirect(q, Deadline(), 1);
      EXPECT_EQ(capped.status, PlanStatus::Failed);
      ++gave_up;
    }
  }
  EXPECT_GT(ok, 60);
  EXPECT_GT(rejected_first, 3) << "the obstacles must refuse some cheapest direct motions";
  EXPECT_GT(gave_up, 1);
}

// The portfolio answers whenever the exact planner does, with the same reason when the ends rule a
// path out; its answer costs at most (1 + margin) times the exact layered answer, starts at the start,
// ends in the goal cube, keeps the actuator limits and is clear under dense sampling.
TEST_F(PortfolioTest, CompleteCertifiedAndWithinTheMarginOfTheExactAnswer) {
  std::mt19937_64 rng(72);
  int ok = 0, roadmap_stage = 0, direct_stage = 0, every_stage = 0, directed = 0;
  for (int i = 0; i < 80; ++i) {
    PlanQuery q = randomQuery(rng, i % 4);
    SCOPED_TRACE("query " + std::to_string(i));
    PortfolioOptions options;
    if (i % 2) options.margin = -1;          // never good enough: every stage runs, the cheapest answer wins
    if (i % 5 == 2) q.options.max_step = 2;  // the direct pairs then bound nothing: every stage runs
    if (i % 3 == 0) {                        // a goal direction: a random configuration's tip tangent, 25 degrees
      std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(rm().configurationCount() - 1));
      q.goal_direction = makeTipDirection(tipTangentOf(rm().lengths(id(rng)), rm().robot()), 25.0);
    }
    PlanResult exact = planner().plan(q);
    PortfolioAnswer a = planPortfolio(planner(), q, Deadline(), options);
    if (exact.status == PlanStatus::NoPath && exact.reason != PlanReason::Disconnected) {
      EXPECT_EQ(a.result.status, PlanStatus::NoPath);
      EXPECT_EQ(a.result.reason, exact.reason);
      continue;
    }
    if (exact.status == PlanStatus::Ok) {
      ASSERT_EQ(a.result.status, PlanStatus::Ok) << a.result.detail;
      EXPECT_LE(a.path.cost, (1 + std::max(options.margin, 0.0)) * exact.cost + 1e-12);
      if (a.roadmap_cost) {
        EXPECT_EQ(*a.roadmap_cost, exact.cost);
      }
      if (options.margin < 0 || q.options.max_step) {
        ASSERT_TRUE(a.roadmap_cost.has_value());
        ++every_stage;
      }
      if (q.options.max_step) {
        EXPECT_FALSE(std::isfinite(a.lower_bound));
      }
    }
    if (a.result.status != PlanStatus::Ok) continue;
    ++ok;
    roadmap_stage += a.stage == PortfolioStage::Roadmap;
    direct_stage += a.stage == PortfolioStage::Direct;
    if (a.optimal) {
      EXPECT_EQ(a.stage, PortfolioStage::Roadmap);
    }
    const std::vector<ArmLengths>& w = a.path.waypoints;
    ASSERT_GE(w.size(), 2u);
    EXPECT_EQ(w.front(), rm().lengths(*q.start_id));
    EXPECT_EQ(cubeOf(forwardKinematics(w.back(), rm().robot()).tip, rm().cubeSize()),
              cubeOf(q.goal_point, rm().cubeSize()));
    if (q.goal_direction) {
      const Eigen::Vector3d t = forwardKinematics(w.back(), rm().robot()).section_end[2].R.col(2);
      EXPECT_LE(std::acos(std::min(1.0, t.dot(q.goal_direction->unit))) * 180 / M_PI, 25.0 + 1e-9);
      ++directed;
    }
    const ValidityChecker limits(rm().robot(), rm().record().disc, q.obstacles, 0.0);
    double cost = 0;
    for (size_t k = 0; k < w.size(); ++k) {
      EXPECT_TRUE(limits.withinActuatorLimits(w[k]));
      if (k == 0) continue;
      cost += weight(w[k - 1], w[k], q.options.metric);
      EXPECT_TRUE(sampledClear(w[k - 1], w[k], q.obstacles)) << "motion " << k;
    }
    EXPECT_NEAR(a.path.cost, cost, 1e-9);
    EXPECT_EQ(a.result.cube_path.size(), a.stage == PortfolioStage::Roadmap ? exact.cube_path.size() : w.size());
  }
  EXPECT_GT(ok, 40);
  EXPECT_GT(direct_stage, 10);
  EXPECT_GT(every_stage, 15);
  EXPECT_GT(directed, 5);
  EXPECT_GT(roadmap_stage, 0) << "some answers must come from the roadmap stage";
}

TEST_F(PortfolioTest, SameAnswerWhateverTheThreadCount) {
  std::mt19937_64 rng(73);
  for (int i = 0; i < 30; ++i) {
    PlanQuery q = randomQuery(rng, i % 4);
    PortfolioAnswer a = planPortfolio(planner(), q, Deadline()), b = planPortfolio(fixture().planner1, q, Deadline());
    ASSERT_EQ(a.result.status, b.result.status);
    if (a.result.status != PlanStatus::Ok) continue;
    EXPECT_EQ(a.stage, b.stage);
    EXPECT_EQ(a.path.cost, b.path.cost);
    EXPECT_EQ(a.path.waypoints, b.path.waypoints);
  }
}

// Spheres between the start's tip and the goal block the direct motion: the answer then comes from the sampling
// stage (or the roadmap's when sampling finds nothing), starts at the start, ends in the goal cube, is clear
// under dense sampling and costs what its waypoints say; no roadmap stage runs after a sampled answer.
TEST_F(PortfolioTest, BlockedDirectMotionsGetACertifiedSampledAnswer) {
  std::mt19937_64 rng(74);
  std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(rm().configurationCount() - 1));
  std::uniform_real_distribution<double> radius(0.04, 0.15), unit(0, 1);
  int sampled = 0, answered = 0;
  for (int i = 0; i < 400 && sampled < 15; ++i) {
    PlanQuery q;
    q.start_id = id(rng);
    q.goal_point = rm().tip(id(rng));
    const Eigen::Vector3d start_tip = rm().tip(*q.start_id);
    for (int k = 0; k < 1 + i % 3; ++k)
      q.obstacles.push_back(
          std::make_shared<Sphere>(start_tip + (0.3 + 0.4 * unit(rng)) * (q.goal_point - start_tip), radius(rng)));
    q.options.metric = i % 2 ? Metric::Angles : Metric::Actuator;
    q.options.timeout_ms = 0;
    const ArmLengths start = rm().lengths(*q.start_id);
    if (inCollision(forwardKinematics(start, rm().robot()), rm().robot(), q.obstacles, 0.0)) continue;
    if (cubeOf(start_tip, rm().cubeSize()) == cubeOf(q.goal_point, rm().cubeSize())) continue;
    const PortfolioAnswer a = planPortfolio(planner(), q, Deadline());
    if (a.result.status != PlanStatus::Ok || std::isfinite(a.stage_times[0].cost)) continue;  // none, or direct
    ASSERT_GE(a.stage_times.size(), 2u);
    SCOPED_TRACE("query " + std::to_string(i));
    ++answered;
    EXPECT_EQ(a.stage_times[1].stage, PortfolioStage::Sampling);
    if (a.stage == PortfolioStage::Sampling) {
      ++sampled;
      for (const auto& st : a.stage_times) EXPECT_NE(st.stage, PortfolioStage::Roadmap);
    }
    const std::vector<ArmLengths>& w = a.path.waypoints;
    ASSERT_GE(w.size(), 2u);
    EXPECT_EQ(w.front(), start);
    EXPECT_EQ(cubeOf(forwardKinematics(w.back(), rm().robot()).tip, rm().cubeSize()),
              cubeOf(q.goal_point, rm().cubeSize()));
    double cost = 0;
    for (size_t k = 1; k < w.size(); ++k) {
      cost += weight(w[k - 1], w[k], q.options.metric);
      EXPECT_TRUE(sampledClear(w[k - 1], w[k], q.obstacles)) << "motion " << k;
    }
    EXPECT_NEAR(a.path.cost, cost, 1e-9);
    EXPECT_GT(a.path.min_clearance, 0.0);
  }
  EXPECT_GE(sampled, 10) << answered << " answered without a direct motion";
}
