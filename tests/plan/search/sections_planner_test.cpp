// The planner on arms of 1, 2, 4 and 5 sections of their own geometry against brute force: a plain Dijkstra
// over the usable cubes, an all-pairs relaxation of the layers with weights from the lengths (each section's
// own r), and clearances by dense sampling of the answer's waypoints and motions.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <map>
#include <queue>
#include <random>
#include <set>

#include "reference_chain.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/motion/motion_check.h"
#include "roadmap/search/planner.h"
#include "section_references.h"
#include "small_roadmap.h"
#include "test_arms.h"

using namespace roadmap;
namespace ref = roadmap::testing::reference;
using roadmap::testing::referencePointClearance;
using roadmap::testing::sampledMotionClearance;
using roadmap::testing::sectionsWeight;

namespace {

// Samples per actuator and cube edge of the arm of n sections: a few thousand to fifty thousand configurations.
roadmap::testing::TestArm armOf(int n) {
  if (n == 1) return roadmap::testing::testArm(1, 16, 0.02);
  if (n == 2) return roadmap::testing::testArm(2, 10, 0.03);
  if (n == 4) return roadmap::testing::testArm(4, 5, 0.05);
  return roadmap::testing::testArm(5, 4, 0.06);
}

// A configuration as the brute force sees it: from the reference grid, not from the roadmap's decoding.
struct Point {
  uint32_t id;
  ArmLengths lengths;
  std::vector<double> angles;  // theta_i, phi_i per section, each with its own r
  std::vector<int> j;          // j1, j2 per section
};

class SectionsPlanner : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    arm_ = armOf(GetParam());
    fixture_ = &roadmap::testing::smallRoadmapOf(arm_.robot, arm_.disc);
    grid_ = std::make_unique<ref::Grid>(arm_.robot, arm_.disc);
    ASSERT_EQ(rm().configurationCount(), grid_->count());
    reach_ = 0;
    for (const SectionGeometry& s : arm_.robot.sections) reach_ += s.L + s.sigma;
  }
  const Roadmap& rm() const { return *fixture_->rm; }
  const RobotDescription& robot() const { return arm_.robot; }

  Point point(uint32_t id) const {
    Point p{id, ArmLengths(robot().sectionCount()), {}, {}};
    const std::vector<int> d = grid_->digits(id);
    for (int s = 0; s < robot().sectionCount(); ++s) {
      const ref::GridSample& g = grid_->sections[s][d[s]];
      p.lengths[s] = {g.l1, g.l2};
      const ref::Arc a = ref::arc(g.l1, g.l2, robot().sections[s].r);
      p.angles.push_back(static_cast<double>(a.theta));
      p.angles.push_back(static_cast<double>(a.phi));
      p.j.push_back(g.j1);
      p.j.push_back(g.j2);
    }
    return p;
  }
  static double weight(const Point& a, const Point& b, Metric metric, const RobotDescription& robot) {
    if (metric == Metric::Actuator) return sectionsWeight(a.lengths, b.lengths, robot, metric);
    double sum = 0;
    for (size_t k = 0; k < a.angles.size(); ++k) {
      const double d = k % 2 == 0 ? std::remainder(a.angles[k] - b.angles[k], 2 * M_PI) : a.angles[k] - b.angles[k];
      sum += d * d;
    }
    return std::sqrt(sum);
  }
  static bool withinMaxStep(const PlanQuery& q, const Point& a, const Point& b) {
    if (!q.options.max_step) return true;
    for (size_t k = 0; k < a.j.size(); ++k)
      if (std::abs(a.j[k] - b.j[k]) > *q.options.max_step) return false;
    return true;
  }
  bool freeConfig(uint32_t id, const ObstacleList& obs, double arm_radius) const {
    return !inCollision(forwardKinematics(point(id).lengths, robot()), robot(), obs, arm_radius);
  }
  std::set<uint64_t> usableCubes(const ObstacleList& obs, double arm_radius) const {
    std::set<uint64_t> out;
    for (uint64_t c = 0; c < rm().grid().cellCount(); ++c)
      for (uint32_t id : rm().configsIn(rm().grid().key(c)))
        if (freeConfig(id, obs, arm_radius)) {
          out.insert(c);
          break;
        }
    return out;
  }
  // Plain Dijkstra over the usable cubes (26 neighbours, Euclidean steps); -1 when unreachable.
  double dijkstraLength(const CubeKey& from, const CubeKey& to, const std::set<uint64_t>& usable) const {
    const CubeGrid& g = rm().grid();
    std::map<uint64_t, double> dist{{g.index(from), 0.0}};
    using Item = std::pair<double, uint64_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
    pq.push({0, g.index(from)});
    while (!pq.empty()) {
      auto [d, c] = pq.top();
      pq.pop();
      if (d > dist[c]) continue;
      if (c == g.index(to)) return d;
      const CubeKey k = g.key(c);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const CubeKey n{k.x + dx, k.y + dy, k.z + dz};
            if ((!dx && !dy && !dz) || !g.contains(n) || !usable.count(g.index(n))) continue;
            const double nd = d + std::sqrt(double(dx * dx + dy * dy + dz * dz));
            auto it = dist.find(g.index(n));
            if (it == dist.end() || nd < it->second) {
              dist[g.index(n)] = nd;
              pq.push({nd, g.index(n)});
            }
          }
    }
    return -1;
  }
  // The motion's clearance sampled densely enough that no configuration between samples is more than 0.5 mm
  // closer than its neighbours (motionSpeedBound, itself checked against finite differences).
  double motionClearance(const PlanQuery& q, uint32_t from, uint32_t to) const {
    const ArmLengths a = point(from).lengths, b = point(to).lengths;
    const MotionSpeedBound bound = motionSpeedBound(a, b, robot());
    double speed = 0;
    for (int s = 0; s < kMaxSections; ++s) speed = std::max({speed, bound.arc[s], bound.joint[s]});
    const int n = std::clamp(static_cast<int>(std::ceil(speed / (2 * kSamplingGap))), 500, 40000);
    return sampledMotionClearance(a, b, robot(), q.obstacles, q.options.arm_radius, n);
  }
  static constexpr double kSamplingGap = 0.0005;
  // Pairs whose sampled clearance is >= kSamplingMargin are clear; those below 0 collide: between the two
  // exclusions lies the exact answer's cost.
  static constexpr double kSamplingMargin = 0.001;

  // The all-pairs relaxation over the cube path, over the pairs whose motion keeps a sampled clearance of at
  // least `clearance` (lazily: the optimum's motions sampled, failing ones excluded, relaxed again).
  double bruteForceCost(const PlanQuery& q, const std::vector<CubeKey>& path, double clearance = 0.0) const {
    std::vector<std::vector<Point>> layers;
    if (q.start_id) layers.push_back({point(*q.start_id)});
    for (size_t i = q.start_id ? 1 : 0; i < path.size(); ++i) {
      std::vector<Point> l;
      for (uint32_t id : rm().configsIn(path[i]))
        if (freeConfig(id, q.obstacles, q.options.arm_radius)) l.push_back(point(id));
      layers.push_back(l);
    }
    std::set<std::pair<uint32_t, uint32_t>> excluded, sampled;
    for (;;) {
      std::vector<std::vector<double>> cost(layers.size());
      std::vector<std::vector<size_t>> pred(layers.size());
      cost[0].assign(layers[0].size(), 0.0);
      for (size_t i = 1; i < layers.size(); ++i) {
        cost[i].assign(layers[i].size(), 1e300);
        pred[i].assign(layers[i].size(), 0);
        for (size_t v = 0; v < layers[i].size(); ++v)
          for (size_t u = 0; u < layers[i - 1].size(); ++u) {
            const Point &from = layers[i - 1][u], &to = layers[i][v];
            if (!withinMaxStep(q, from, to) || excluded.count({from.id, to.id})) continue;
            const double c = cost[i - 1][u] + weight(from, to, q.options.metric, robot());
            if (c < cost[i][v]) cost[i][v] = c, pred[i][v] = u;
          }
      }
      if (cost.back().empty()) return 1e300;
      size_t v = std::min_element(cost.back().begin(), cost.back().end()) - cost.back().begin();
      const double best = cost.back()[v];
      if (best >= 1e299 || q.obstacles.empty()) return best;
      bool all_clear = true;
      for (size_t i = layers.size() - 1; i > 0; --i) {
        const size_t u = pred[i][v];
        const std::pair<uint32_t, uint32_t> pair{layers[i - 1][u].id, layers[i][v].id};
        if (sampled.insert(pair).second && motionClearance(q, pair.first, pair.second) < clearance) {
          excluded.insert(pair);
          all_clear = false;
        }
        v = u;
      }
      if (all_clear) return best;
    }
  }

  void checkAnswer(const PlanQuery& q, const PlanResult& r) const {
    const double d = rm().cubeSize();
    std::set<uint64_t> usable = usableCubes(q.obstacles, q.options.arm_radius);
    const CubeKey qs = cubeOf(q.start_id ? rm().tip(*q.start_id) : q.start_point, d), qt = cubeOf(q.goal_point, d);
    const bool goal_ok = rm().grid().contains(qt) && usable.count(rm().grid().index(qt));
    const bool start_ok = q.start_id ? freeConfig(*q.start_id, q.obstacles, q.options.arm_radius)
                                     : rm().grid().contains(qs) && usable.count(rm().grid().index(qs));
    if (q.start_id) usable.insert(rm().grid().index(qs));
    const double ref_len = goal_ok && start_ok ? dijkstraLength(qs, qt, usable) : -1;
    if (ref_len < 0) {
      ASSERT_EQ(r.status, PlanStatus::NoPath) << "brute force finds no path";
      if (!start_ok) {
        EXPECT_TRUE(r.reason == PlanReason::StartInCollision || r.reason == PlanReason::StartOutsideWorkspace ||
                    r.reason == PlanReason::GoalBlocked || r.reason == PlanReason::GoalOutsideWorkspace)
            << reasonName(r.reason);
      } else if (!goal_ok) {
        EXPECT_TRUE(r.reason == PlanReason::GoalOutsideWorkspace || r.reason == PlanReason::GoalBlocked)
            << reasonName(r.reason);
      } else {
        EXPECT_EQ(r.reason, PlanReason::Disconnected);
      }
      return;
    }
    if ((q.options.max_step || !q.obstacles.empty()) && r.status == PlanStatus::NoPath &&
        r.reason == PlanReason::Disconnected && !r.cube_path.empty()) {
      // The cube path exists, but no sequence of configurations along it keeps within max_step with clear motions.
      EXPECT_GE(bruteForceCost(q, r.cube_path, kSamplingMargin), 1e299);
      return;
    }
    ASSERT_EQ(r.status, PlanStatus::Ok) << "brute force finds a cube path of length " << ref_len;
    ASSERT_EQ(r.cube_path.front(), qs);
    ASSERT_EQ(r.cube_path.back(), qt);
    double len = 0;
    for (size_t i = 1; i < r.cube_path.size(); ++i) {
      const int dx = std::abs(r.cube_path[i].x - r.cube_path[i - 1].x),
                dy = std::abs(r.cube_path[i].y - r.cube_path[i - 1].y),
                dz = std::abs(r.cube_path[i].z - r.cube_path[i - 1].z);
      ASSERT_EQ(std::max({dx, dy, dz}), 1);
      len += std::sqrt(double(dx * dx + dy * dy + dz * dz));
      EXPECT_TRUE(usable.count(rm().grid().index(r.cube_path[i])));
    }
    EXPECT_NEAR(len, ref_len, 1e-9);
    // One waypoint per cube, its tip in it by the reference chain, free under dense sampling of the arm.
    const std::vector<uint32_t> ids = r.path.roadmapIds();
    ASSERT_EQ(ids.size(), r.cube_path.size());
    if (q.start_id) {
      EXPECT_EQ(ids.front(), *q.start_id);
    }
    double sum = 0;
    for (size_t i = 0; i < ids.size(); ++i) {
      ASSERT_LT(ids[i], grid_->count());
      const Point p = point(ids[i]);
      for (int s = 0; s < robot().sectionCount(); ++s)
        for (int c = 0; c < 2; ++c) EXPECT_NEAR(r.path.waypoints[i].lengths[s][c], p.lengths[s][c], 1e-16);
      const ref::Vec3 tip = ref::chain(ref::Lengths(grid_->lengths(ids[i])), robot()).tip();
      EXPECT_TRUE(ref::inCubeOf(tip, r.cube_path[i], d)) << "waypoint " << i;
      if (!q.obstacles.empty()) {
        EXPECT_GE(referencePointClearance(p.lengths, robot(), q.obstacles, 200), q.options.arm_radius)
            << "waypoint " << i;
      }
      if (i > 0) {
        const Point prev = point(ids[i - 1]);
        sum += weight(prev, p, q.options.metric, robot());
        EXPECT_TRUE(withinMaxStep(q, prev, p)) << "waypoint " << i;
      }
    }
    EXPECT_NEAR(r.cost, sum, 1e-9);
    EXPECT_EQ(r.cost, pathCost(r.path, rm().robot(), q.options.metric));
    if (q.obstacles.empty()) {
      EXPECT_NEAR(r.cost, bruteForceCost(q, r.cube_path), 1e-9);
      return;
    }
    EXPECT_GE(r.cost, bruteForceCost(q, r.cube_path, 0.0) - 1e-9);
    EXPECT_LE(r.cost, bruteForceCost(q, r.cube_path, kSamplingMargin) + 1e-9);
    double clearance = INFINITY;
    for (size_t i = 1; i < ids.size(); ++i) clearance = std::min(clearance, motionClearance(q, ids[i - 1], ids[i]));
    EXPECT_GT(clearance, 0.0) << "a motion of the answer collides under dense sampling";
    if (ids.size() > 1) {
      EXPECT_LE(r.stats.min_clearance, clearance + 1e-12);
      EXPECT_GE(r.stats.min_clearance, clearance - kSamplingGap - kClearanceTolerance);
    }
  }

  PlanQuery randomQuery(std::mt19937_64& rng, int spheres, bool point_start) const {
    std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(rm().configurationCount() - 1));
    std::uniform_real_distribution<double> radius(0.07 * reach_, 0.5 * reach_), unit(0, 1);
    PlanQuery q;
    if (point_start)
      q.start_point = rm().tip(id(rng));
    else
      q.start_id = id(rng);
    q.goal_point = rm().tip(id(rng));
    for (int k = 0; k < spheres; ++k) q.obstacles.push_back(std::make_shared<Sphere>(rm().tip(id(rng)), radius(rng)));
    q.options.metric = unit(rng) < 0.5 ? Metric::Angles : Metric::Actuator;
    if (unit(rng) < 0.3) q.options.arm_radius = 0.005;
    q.options.timeout_ms = 0;
    return q;
  }

  roadmap::testing::TestArm arm_;
  roadmap::testing::SmallRoadmap* fixture_ = nullptr;
  std::unique_ptr<ref::Grid> grid_;
  double reach_ = 0;
};

}  // namespace

TEST_P(SectionsPlanner, MatchesBruteForceWithoutObstacles) {
  std::mt19937_64 rng(100 + GetParam());
  int ok = 0;
  for (int i = 0; i < 40; ++i) {
    const PlanQuery q = randomQuery(rng, 0, i % 4 == 3);
    const PlanResult r = fixture_->planner.plan(q);
    SCOPED_TRACE("query " + std::to_string(i));
    checkAnswer(q, r);
    ok += r.status == PlanStatus::Ok && r.path.size() > 2;
  }
  EXPECT_GE(ok, 20);
}

TEST_P(SectionsPlanner, MatchesBruteForceWithObstacles) {
  std::mt19937_64 rng(200 + GetParam());
  int ok = 0, no_path = 0;
  uint64_t rejected = 0;
  for (int i = 0; i < 24; ++i) {
    const PlanQuery q = randomQuery(rng, 1 + i % 3, i % 5 == 4);
    const PlanResult r = fixture_->planner.plan(q);
    SCOPED_TRACE("query " + std::to_string(i));
    checkAnswer(q, r);
    const PlanResult one = fixture_->planner1.plan(q);
    EXPECT_EQ(one.status, r.status);
    EXPECT_EQ(one.cost, r.cost);
    ok += r.status == PlanStatus::Ok;
    no_path += r.status == PlanStatus::NoPath;
    rejected += r.stats.edges_rejected;
  }
  std::printf("%d sections: %d ok, %d no path, %llu motions rejected\n", GetParam(), ok, no_path,
              static_cast<unsigned long long>(rejected));
  EXPECT_GE(ok, 6);
  EXPECT_GE(no_path, 2);
}

TEST_P(SectionsPlanner, ExcludesMotionsThroughObstaclesOnTheFreeAnswer) {
  // Small spheres on the arm midway through motions of the obstacle-free answer: its waypoints may stay free
  // while its motions collide, so the answer has to change.
  std::mt19937_64 rng(300 + GetParam());
  std::uniform_real_distribution<double> unit(0, 1);
  uint64_t rejected = 0;
  int changed = 0;
  for (int i = 0; i < 16; ++i) {
    PlanQuery q = randomQuery(rng, 0, i % 4 == 3);
    const PlanResult free = fixture_->planner.plan(q);
    if (free.status != PlanStatus::Ok || free.path.size() < 3) continue;
    for (int k = 0; k < 2; ++k) {
      const size_t e = 1 + rng() % (free.path.size() - 1);
      const ArmLengths mid = roadmap::testing::lengthsAlongSections(free.path.waypoints[e - 1].lengths,
                                                                    free.path.waypoints[e].lengths, 1, 2);
      const ref::Lengths l = roadmap::testing::referenceLengths(mid);
      const ref::Chain c = ref::chain(l, robot());
      const int s = static_cast<int>(rng() % robot().sectionCount());
      const ref::Vec3 p = ref::backbonePoint(c, l, robot(), s, 0.2 + 0.8 * unit(rng));
      q.obstacles.push_back(std::make_shared<Sphere>(p.cast<double>(), (0.004 + 0.01 * unit(rng)) * reach_ / 0.45));
    }
    const PlanResult r = fixture_->planner.plan(q);
    SCOPED_TRACE("query " + std::to_string(i));
    checkAnswer(q, r);
    rejected += r.stats.edges_rejected;
    changed += r.status != PlanStatus::Ok || r.cost > free.cost;
  }
  std::printf("%d sections: %d answers changed, %llu motions rejected\n", GetParam(), changed,
              static_cast<unsigned long long>(rejected));
  EXPECT_GE(rejected, 3u);
  EXPECT_GE(changed, 3);
}

TEST_P(SectionsPlanner, MaxStepMatchesBruteForce) {
  std::mt19937_64 rng(400 + GetParam());
  for (int i = 0; i < 16; ++i) {
    PlanQuery q = randomQuery(rng, i % 4 == 3 ? 1 : 0, false);
    q.options.max_step = 1 + i % 3;
    const PlanResult r = fixture_->planner.plan(q);
    SCOPED_TRACE("query " + std::to_string(i));
    checkAnswer(q, r);
  }
}

INSTANTIATE_TEST_SUITE_P(Arms, SectionsPlanner, ::testing::Values(1, 2, 4, 5),
                         [](const ::testing::TestParamInfo<int>& p) { return std::to_string(p.param) + "Sections"; });
