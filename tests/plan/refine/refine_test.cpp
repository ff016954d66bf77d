// Refinement (docs/spec.md 10.2) against independent references on a small roadmap: costs recomputed
// from the lengths, cubes and ellipse from the model's own definitions, motions by dense sampling.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Geometry>

#include "refine_problem.h"
#include "refine_references.h"
#include "roadmap/api/engine.h"
#include "roadmap/pipeline/refined_plan.h"
#include "small_roadmap.h"

using namespace roadmap;

namespace {

using roadmap::refine_references::lengthsAlong;
using roadmap::refine_references::referenceCost;

// Smallest distance of the arm to the spheres minus arm_radius over the motion a -> b, sampled densely.
double sampledMotionClearance(const ArmLengths& a, const ArmLengths& b, const RobotDescription& robot,
                              const std::vector<Sphere>& spheres, double arm_radius, int steps = 200,
                              int per_section = 200) {
  double best = 1e300;
  for (int s = 0; s <= steps; ++s) {
    ArmPose pose = forwardKinematics(lengthsAlong(a, b, s, steps), robot);
    for (int i = 0; i < robot.sectionCount(); ++i)
      for (int k = 0; k <= per_section; ++k) {
        Eigen::Vector3d p =
            applyFrame(pose.section_base[i], sectionPoint(pose.arcs[i], robot.sections[i].L, double(k) / per_section));
        for (const Sphere& sp : spheres) best = std::min(best, (p - sp.center()).norm() - sp.radius() - arm_radius);
      }
  }
  return best;
}

class RefineTest : public roadmap::testing::SmallRoadmapTest<12, 30> {
 protected:
  // Every property docs/spec.md 10.2 asks of a refined answer, checked from the lengths.
  // The exact answer to q (which must be found) and its refinement by `mode`, checked by checkRefined; false
  // when the exact path is too short to refine (under three waypoints).
  bool refinedAndChecked(const PlanQuery& q, RefineMode mode, PlanResult& none, RefinedPath& p) {
    none = planner().plan(q);
    EXPECT_EQ(none.status, PlanStatus::Ok);
    if (none.status != PlanStatus::Ok || none.path.size() < 3) return false;
    p = refineAnswer(planner(), q, none, mode, Deadline());
    checkRefined(q, none, p, mode);
    return true;
  }
  void checkRefined(const PlanQuery& q, const PlanResult& none, const RefinedPath& p, RefineMode mode) {
    const RobotDescription& robot = rm().robot();
    const Discretization& disc = rm().record().disc;
    ASSERT_FALSE(p.waypoints.empty());
    EXPECT_EQ(p.waypoints.front(), none.path.waypoints.front().lengths) << "starts at the start configuration";
    const double cost = referenceCost(p.waypoints, robot, q.options.metric);
    EXPECT_NEAR(cost, p.cost, 1e-9);
    std::vector<ArmLengths> none_path;
    for (const Waypoint& w : none.path.waypoints) none_path.push_back(rm().lengths(*w.id));
    EXPECT_LE(cost, referenceCost(none_path, robot, q.options.metric) + 1e-12) << "costs more than \"none\"";
    EXPECT_NEAR(p.roadmap_cost, none.cost, 1e-12);
    const CubeKey goal = cubeOf(q.goal_point, disc.cube_size);
    EXPECT_EQ(cubeOf(forwardKinematics(p.waypoints.back(), robot).tip, disc.cube_size), goal)
        << "ends in the goal cube";
    if (mode == RefineMode::Cubes) {
      ASSERT_EQ(p.waypoints.size(), none.cube_path.size());
      for (size_t i = 0; i < p.waypoints.size(); ++i)
        EXPECT_EQ(cubeOf(forwardKinematics(p.waypoints[i], robot).tip, disc.cube_size), none.cube_path[i])
            << "waypoint " << i << " outside its cube";
    }
    for (size_t i = 0; i < p.waypoints.size(); ++i) {
      for (int s = 0; s < robot.sectionCount(); ++s) {
        const double l1 = p.waypoints[i][s][0], l2 = p.waypoints[i][s][1];
        const SectionSampling& range = disc.sections[s];
        EXPECT_GE(robot.sections[s].ellipse(l1, l2), 0.0)
            << "waypoint " << i << " section " << s << " outside its ellipse";
        EXPECT_TRUE(l1 >= range.length_min && l1 <= range.length_max && l2 >= range.length_min &&
                    l2 <= range.length_max);
      }
      if (p.ids[i]) {
        EXPECT_EQ(rm().lengths(*p.ids[i]), p.waypoints[i]) << "an id names the waypoint's sample";
      }
    }
  }
};

std::vector<std::pair<uint32_t, uint32_t>> randomPairs(const Roadmap& rm, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::pair<uint32_t, uint32_t>> out;
  for (int i = 0; i < n; ++i)
    out.push_back({static_cast<uint32_t>(rng() % rm.configurationCount()),
                   static_cast<uint32_t>(rng() % rm.configurationCount())});
  return out;
}

TEST_F(RefineTest, RefinedAnswersKeepEveryConstraintAndNeverCostMore) {
  for (Metric metric : {Metric::Angles, Metric::Actuator})
    for (RefineMode mode : {RefineMode::Cubes, RefineMode::Free}) {
      int improved = 0, answered = 0;
      for (auto [start, goal] : randomPairs(rm(), 12, metric == Metric::Angles ? 3 : 4)) {
        PlanQuery q;
        q.start_id = start;
        q.goal_point = rm().tip(goal);
        q.options.metric = metric;
        SCOPED_TRACE(std::string(refineModeName(mode)) + " " + std::to_string(start) + " -> " + std::to_string(goal));
        PlanResult none;
        RefinedPath p;
        if (!refinedAndChecked(q, mode, none, p)) continue;
        ++answered;
        improved += p.improved && p.cost < 0.95 * none.cost;
      }
      // The optimizer must actually do something: most answers of a coarse roadmap can be shortened.
      EXPECT_GE(improved, answered * 3 / 4) << refineModeName(mode) << " improved " << improved << " of " << answered;
    }
}

// The direction row (t . d >= cos a on the last waypoint) and its Jacobian against central differences.
TEST_F(RefineTest, DirectionRowJacobianMatchesDifferences) {
  const RobotDescription& robot = rm().robot();
  std::mt19937_64 rng(17);
  for (Metric metric : {Metric::Angles, Metric::Actuator})
    for (int i = 0; i < 20; ++i) {
      refine::ProblemSpec spec;
      spec.robot = &robot;
      spec.disc = rm().record().disc;
      spec.metric = metric;
      spec.start = rm().lengths(static_cast<uint32_t>(rng() % rm().configurationCount()));
      spec.boxes.resize(2);
      ObstacleList none;
      spec.obstacles = &none;
      spec.end_direction = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
      spec.end_cos_tolerance = std::cos(20 * M_PI / 180);
      const auto problem = refine::makePathProblem(spec);
      std::vector<ArmLengths> wps = {rm().lengths(static_cast<uint32_t>(rng() % rm().configurationCount())),
                                     rm().lengths(static_cast<uint32_t>(rng() % rm().configurationCount()))};
      std::vector<double> x = problem->encode(wps);
      const int m = problem->rowsPerWaypoint(), row = problem->directionRow(), vars = problem->varsPerWaypoint();
      ASSERT_EQ(row, m - 1);
      std::vector<double> c(m), jac(vars * m), cp(m), cm(m);
      problem->waypointConstraints(1, &x[vars], c.data(), jac.data());
      const Eigen::Vector3d t = forwardKinematics(problem->decodeOne(&x[vars]), robot).section_end.back().R.col(2);
      EXPECT_NEAR(c[row], spec.end_cos_tolerance + spec.direction_margin - t.dot(*spec.end_direction), 1e-9);
      for (int v = 0; v < vars; ++v) {
        const double h = 1e-6;
        std::vector<double> xp = x, xm = x;
        xp[vars + v] += h;
        xm[vars + v] -= h;
        problem->waypointConstraints(1, &xp[vars], cp.data(), nullptr);
        problem->waypointConstraints(1, &xm[vars], cm.data(), nullptr);
        EXPECT_NEAR(jac[vars * row + v], (cp[row] - cm[row]) / (2 * h), 1e-5) << "column " << v;
      }
      problem->waypointConstraints(0, &x[0], c.data(), nullptr);
      EXPECT_EQ(c[row], -1.0) << "only the last waypoint carries the direction";
    }
}

// A goal direction is a constraint of the refinement: every refined answer ends within the tolerance.
TEST_F(RefineTest, RefinedAnswersKeepTheGoalDirection) {
  const RobotDescription& robot = rm().robot();
  for (RefineMode mode : {RefineMode::Cubes, RefineMode::Free})
    for (double tol : {5.0, 20.0}) {
      int improved = 0, answered = 0;
      for (auto [start, goal] : randomPairs(rm(), 12, 11)) {
        PlanQuery q;
        q.start_id = start;
        q.goal_point = rm().tip(goal);
        // The goal configuration's own direction, turned by a little less than the tolerance.
        Eigen::Vector3d t = forwardKinematics(rm().lengths(goal), robot).section_end.back().R.col(2);
        Eigen::Vector3d axis = t.unitOrthogonal();
        Eigen::Vector3d d = Eigen::AngleAxisd(0.8 * tol * M_PI / 180, axis) * t;
        q.goal_direction = makeTipDirection(d, tol);
        SCOPED_TRACE(std::string(refineModeName(mode)) + " " + std::to_string(start) + " -> " + std::to_string(goal));
        PlanResult none;
        RefinedPath p;
        if (!refinedAndChecked(q, mode, none, p)) continue;
        ++answered;
        const Eigen::Vector3d end = forwardKinematics(p.waypoints.back(), robot).section_end.back().R.col(2);
        const double angle = std::acos(std::clamp(end.dot(d.normalized()), -1.0, 1.0)) * 180 / M_PI;
        EXPECT_LE(angle, tol) << "a refined answer ends outside the direction's tolerance";
        improved += p.improved;
      }
      EXPECT_GE(improved, answered / 2) << refineModeName(mode) << " improved " << improved << " of " << answered;
    }
}

TEST_F(RefineTest, MotionsStayClearOfObstaclesUnderDenseSampling) {
  const double arm_radius = 0.004;
  int checked = 0, improved = 0;
  for (auto [start, goal] : randomPairs(rm(), 30, 11)) {
    // A sphere near the middle of the straight line between start and goal tips.
    const Eigen::Vector3d a = rm().tip(start), b = rm().tip(goal);
    std::vector<Sphere> spheres{Sphere(0.5 * (a + b) + Eigen::Vector3d(0.0, 0.0, 0.02), 0.05)};
    PlanQuery q;
    q.start_id = start;
    q.goal_point = b;
    q.options.arm_radius = arm_radius;
    for (const Sphere& s : spheres) q.obstacles.push_back(std::make_shared<Sphere>(s));
    PlanResult none = planner().plan(q);
    if (none.status != PlanStatus::Ok || none.path.size() < 3) continue;
    for (RefineMode mode : {RefineMode::Cubes, RefineMode::Free}) {
      RefinedPath p = refineAnswer(planner(), q, none, mode, Deadline());
      SCOPED_TRACE(std::string(refineModeName(mode)) + " " + std::to_string(start) + " -> " + std::to_string(goal));
      checkRefined(q, none, p, mode);
      ++checked;
      improved += p.improved;
      for (size_t i = 1; i < p.waypoints.size(); ++i)
        EXPECT_GT(sampledMotionClearance(p.waypoints[i - 1], p.waypoints[i], rm().robot(), spheres, arm_radius), 0.0)
            << "motion " << i - 1 << " -> " << i << " touches the obstacle";
    }
  }
  EXPECT_GE(checked, 10);
  EXPECT_GE(improved, checked / 2);
}

TEST_F(RefineTest, AnswersAreIdenticalWithOneAndTwoThreads) {
  Engine one(fixture().rm, &fixture().pool1, {}), two(fixture().rm, &fixture().pool2, {});
  for (auto [start, goal] : randomPairs(rm(), 6, 21))
    for (const char* mode : {"none", "cubes", "free"}) {
      const Eigen::Vector3d g = rm().tip(goal);
      nlohmann::json req = {{"start", {{"id", start}}},
                            {"goal", {{"point", {g[0], g[1], g[2]}}}},
                            {"obstacles", {{{"type", "sphere"}, {"center", {0.05, 0.05, 0.2}}, {"radius", 0.05}}}},
                            {"options", {{"refine", mode}, {"arm_radius", 0.002}}}};
      nlohmann::json a = one.plan(req), b = two.plan(req);
      for (auto* j : {&a, &b}) (*j)["stats"].erase("time_ms"), (*j)["stats"].erase("refine_ms");
      EXPECT_EQ(a.dump(), b.dump()) << mode;
      if (a["status"] == "ok") {
        EXPECT_EQ(a["refine"], mode);
      }
    }
}

TEST_F(RefineTest, RefineOptionIsChecked) {
  Engine engine(fixture().rm, &fixture().pool2, {});
  const Eigen::Vector3d g = rm().tip(7);
  nlohmann::json req = {
      {"start", {{"id", 1}}}, {"goal", {{"point", {g[0], g[1], g[2]}}}}, {"options", {{"refine", "smooth"}}}};
  try {
    engine.plan(req);
    FAIL() << "refine: \"smooth\" accepted";
  } catch (const RequestError& e) {
    EXPECT_EQ(e.code, ErrorCode::InvalidField);
    EXPECT_NE(std::string(e.what()).find("options.refine"), std::string::npos) << e.what();
  }
}

}  // namespace
