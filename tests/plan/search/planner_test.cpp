// The planner against independent brute force on small roadmaps.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cstdio>
#include <functional>
#include <map>
#include <queue>
#include <random>
#include <set>

#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/ik/ik_baseline.h"
#include "roadmap/search/planner.h"
#include "test_support.h"

using namespace roadmap;

namespace {

using roadmap::testing::referenceWeight;

// --- independent references -------------------------------------------------------

// Distance from an obstacle to the arm, by dense sampling of every arc and joint segment
// (through the Obstacle interface: only its point distance is trusted).
double sampledClearance(const ArmPose& pose, const RobotDescription& robot, const Obstacle& o, int n = 2000) {
  double best = 1e300;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k <= n; ++k)
      best = std::min(best, o.distanceToPoint(
                                applyFrame(pose.section_base[i], sectionPoint(pose.arcs[i], robot.L, double(k) / n))));
    const Frame& e = pose.section_end[i];
    if (robot.sigma > 0)
      for (int k = 0; k <= n; ++k)
        best = std::min(best, o.distanceToPoint(e.p + robot.sigma * double(k) / n * e.R.col(2)));
  }
  return best;
}

struct Fixture {
  std::string store;
  std::shared_ptr<const Roadmap> rm;
  std::unique_ptr<ThreadPool> pool1, pool2;
  std::unique_ptr<Planner> planner, planner1;
};
Fixture* fx = nullptr;

class PlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fx = new Fixture;
    fx->store = roadmap::testing::scratchDir("planner");
    BuildOptions opt;
    opt.store_dir = fx->store;
    opt.disc.samples_per_actuator = 10;
    opt.disc.cube_size = 0.05;
    buildRoadmap(opt);
    fx->rm = Roadmap::openNewest(fx->store);
    fx->pool1 = std::make_unique<ThreadPool>(1);
    fx->pool2 = std::make_unique<ThreadPool>(2);
    fx->planner = std::make_unique<Planner>(fx->rm, fx->pool2.get());
    fx->planner1 = std::make_unique<Planner>(fx->rm, fx->pool1.get());
  }
  const Roadmap& rm() { return *fx->rm; }
  const Planner& planner() { return *fx->planner; }

  bool freeConfig(uint32_t id, const ObstacleList& obs, double arm_radius) {
    ArmPose pose = forwardKinematics(rm().lengths(id), rm().robot());
    return !inCollision(pose, rm().robot(), obs, arm_radius);
  }
  // Cubes (linear index) holding at least one collision-free configuration.
  std::set<uint64_t> usableCubes(const ObstacleList& obs, double arm_radius) {
    std::set<uint64_t> out;
    for (uint64_t c = 0; c < rm().grid().cellCount(); ++c)
      for (uint32_t id : rm().configsIn(rm().grid().key(c)))
        if (freeConfig(id, obs, arm_radius)) {
          out.insert(c);
          break;
        }
    return out;
  }
  // Plain Dijkstra over the usable cubes; -1 when unreachable.
  double dijkstraLength(const CubeKey& from, const CubeKey& to, const std::set<uint64_t>& usable) {
    const CubeGrid& g = rm().grid();
    std::map<uint64_t, double> dist;
    using Item = std::pair<double, uint64_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
    dist[g.index(from)] = 0;
    pq.push({0, g.index(from)});
    while (!pq.empty()) {
      auto [d, c] = pq.top();
      pq.pop();
      if (d > dist[c]) continue;
      if (c == g.index(to)) return d;
      CubeKey k = g.key(c);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            CubeKey n{k.x + dx, k.y + dy, k.z + dz};
            if ((!dx && !dy && !dz) || !g.contains(n) || !usable.count(g.index(n))) continue;
            double nd = d + std::sqrt(double(dx * dx + dy * dy + dz * dz));
            auto it = dist.find(g.index(n));
            if (it == dist.end() || nd < it->second) {
              dist[g.index(n)] = nd;
              pq.push({nd, g.index(n)});
            }
          }
    }
    return -1;
  }
  // Smallest exact obstacle distance minus arm_radius over 4001 configurations of the linear motion.
  double motionClearanceBySampling(const PlanQuery& q, uint32_t from, uint32_t to) {
    const RobotDescription& robot = rm().robot();
    ArmLengths a = rm().lengths(from), b = rm().lengths(to);
    const int n = 4000;
    double best = 1e300;
    for (int k = 0; k <= n; ++k) {
      ArmLengths l;
      for (int s = 0; s < 3; ++s)
        for (int c = 0; c < 2; ++c) l[s][c] = a[s][c] + (b[s][c] - a[s][c]) * k / n;
      ArmPose pose = forwardKinematics(l, robot);
      for (const auto& o : q.obstacles)
        for (int s = 0; s < 3; ++s)
          best = std::min(best, o->distanceToArc(pose.section_base[s], pose.arcs[s], robot.L) - q.options.arm_radius);
    }
    return best;
  }
  // All-pairs relaxation over the given cube path, from the weights of referenceWeight, over the pairs whose
  // motion keeps a sampled clearance of at least `clearance` (none excluded without obstacles). Lazy: the
  // answer's own motions are sampled, failing pairs excluded, and the layers relaxed again.
  struct ReferencePoint {
    uint32_t id;
    ArmLengths lengths;
    ArcParams arcs[3];
    int j[6];
  };
  ReferencePoint referencePoint(uint32_t id) {
    ReferencePoint p{id, rm().lengths(id), {}, {}};
    SectionOrdinals o = rm().ordinals(id);
    for (int s = 0; s < 3; ++s) {
      p.arcs[s] = arcFromLengths(p.lengths[s][0], p.lengths[s][1], rm().robot().r);
      p.j[2 * s] = rm().samples()[o.s[s]].j1;
      p.j[2 * s + 1] = rm().samples()[o.s[s]].j2;
    }
    return p;
  }
  // referenceWeight on precomputed arcs.
  static double pairWeight(const ReferencePoint& a, const ReferencePoint& b, Metric metric) {
    if (metric == Metric::Actuator) return referenceWeight(a.lengths, b.lengths, metric, 0.0);
    double sum = 0;
    for (int i = 0; i < 3; ++i) {
      double dt = std::remainder(a.arcs[i].theta - b.arcs[i].theta, 2 * M_PI);
      sum += dt * dt + (a.arcs[i].phi - b.arcs[i].phi) * (a.arcs[i].phi - b.arcs[i].phi);
    }
    return std::sqrt(sum);
  }
  static bool withinMaxStep(const PlanQuery& q, const ReferencePoint& a, const ReferencePoint& b) {
    if (!q.options.max_step) return true;
    for (int k = 0; k < 6; ++k)
      if (std::abs(a.j[k] - b.j[k]) > *q.options.max_step) return false;
    return true;
  }
  // All-pairs relaxation over the given cube path, from the weights of referenceWeight, over the pairs whose
  // motion keeps a sampled clearance of at least `clearance` (none excluded without obstacles). Lazy: the
  // answer's own motions are sampled, failing pairs excluded, and the layers relaxed again.
  // goal_filter (a goal direction): the last layer keeps only the configurations it accepts.
  double bruteForceCost(const PlanQuery& q, const std::vector<CubeKey>& path, double clearance = 0.0,
                        const std::function<bool(uint32_t)>& goal_filter = nullptr) {
    std::vector<std::vector<ReferencePoint>> layers;
    if (q.start_id) layers.push_back({referencePoint(*q.start_id)});
    for (size_t i = q.start_id ? 1 : 0; i < path.size(); ++i) {
      std::vector<ReferencePoint> l;
      for (uint32_t id : rm().configsIn(path[i]))
        if (freeConfig(id, q.obstacles, q.options.arm_radius) &&
            (!goal_filter || i + 1 < path.size() || goal_filter(id)))
          l.push_back(referencePoint(id));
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
            const ReferencePoint &from = layers[i - 1][u], &to = layers[i][v];
            if (!withinMaxStep(q, from, to) || (!excluded.empty() && excluded.count({from.id, to.id}))) continue;
            double c = cost[i - 1][u] + pairWeight(from, to, q.options.metric);
            if (c < cost[i][v]) {
              cost[i][v] = c;
              pred[i][v] = u;
            }
          }
      }
      size_t v = std::min_element(cost.back().begin(), cost.back().end()) - cost.back().begin();
      double best = cost.back()[v];
      if (best >= 1e299 || q.obstacles.empty()) return best;
      bool all_clear = true;
      for (size_t i = layers.size() - 1; i > 0; --i) {
        size_t u = pred[i][v];
        std::pair<uint32_t, uint32_t> pair{layers[i - 1][u].id, layers[i][v].id};
        if (sampled.insert(pair).second && motionClearanceBySampling(q, pair.first, pair.second) < clearance) {
          excluded.insert(pair);
          all_clear = false;
        }
        v = u;
      }
      if (all_clear) return best;
    }
  }
  // Sampling is decisive only away from zero: between the pairs whose sampled clearance is >= 0 (some of
  // which may collide between samples) and those >= 2 mm (all clear), the exact answer's cost is bracketed.
  static constexpr double kSamplingMargin = 0.002;

  void checkAnswer(const PlanQuery& q, const PlanResult& r) {
    const double d = rm().cubeSize();
    ObstacleList obs = q.obstacles;
    std::set<uint64_t> usable = usableCubes(obs, q.options.arm_radius);
    CubeKey qs = cubeOf(q.start_id ? rm().tip(*q.start_id) : q.start_point, d), qt = cubeOf(q.goal_point, d);
    bool goal_ok = rm().grid().contains(qt) && usable.count(rm().grid().index(qt));
    bool start_ok = q.start_id ? freeConfig(*q.start_id, obs, q.options.arm_radius)
                               : rm().grid().contains(qs) && usable.count(rm().grid().index(qs));
    if (q.start_id) usable.insert(rm().grid().index(qs));
    double ref_len = goal_ok && start_ok ? dijkstraLength(qs, qt, usable) : -1;
    if (ref_len < 0) {
      ASSERT_EQ(r.status, PlanStatus::NoPath) << "brute force finds no path";
      if (!goal_ok) {
        EXPECT_TRUE(r.reason == PlanReason::GoalOutsideWorkspace || r.reason == PlanReason::GoalBlocked ||
                    r.reason == PlanReason::StartInCollision || r.reason == PlanReason::StartOutsideWorkspace);
      } else if (!start_ok) {
        EXPECT_TRUE(r.reason == PlanReason::StartInCollision || r.reason == PlanReason::StartOutsideWorkspace);
      } else {
        EXPECT_EQ(r.reason, PlanReason::Disconnected);
      }
      return;
    }
    if ((q.options.max_step || !q.obstacles.empty()) && r.status == PlanStatus::NoPath &&
        r.reason == PlanReason::Disconnected && !r.cube_path.empty()) {
      // The cube path exists, but no sequence along it keeps within max_step with clear motions.
      EXPECT_GE(bruteForceCost(q, r.cube_path, kSamplingMargin), 1e299);
      return;
    }
    ASSERT_EQ(r.status, PlanStatus::Ok) << "brute force finds a path of length " << ref_len;
    // The cube path: right ends, adjacent steps, shortest length.
    ASSERT_EQ(r.cube_path.front(), qs);
    ASSERT_EQ(r.cube_path.back(), qt);
    double len = 0;
    for (size_t i = 1; i < r.cube_path.size(); ++i) {
      int dx = std::abs(r.cube_path[i].x - r.cube_path[i - 1].x),
          dy = std::abs(r.cube_path[i].y - r.cube_path[i - 1].y),
          dz = std::abs(r.cube_path[i].z - r.cube_path[i - 1].z);
      ASSERT_TRUE(std::max({dx, dy, dz}) == 1);
      len += std::sqrt(double(dx * dx + dy * dy + dz * dz));
      EXPECT_TRUE(usable.count(rm().grid().index(r.cube_path[i])));
    }
    EXPECT_NEAR(len, ref_len, 1e-9);
    // Waypoints: one per cube, in it, collision-free by dense sampling.
    const std::vector<uint32_t> waypoints = r.path.roadmapIds();
    ASSERT_EQ(waypoints.size(), r.cube_path.size());
    if (q.start_id) {
      EXPECT_EQ(waypoints.front(), *q.start_id);
    }
    double sum = 0;
    for (size_t i = 0; i < waypoints.size(); ++i) {
      ArmPose pose = forwardKinematics(rm().lengths(waypoints[i]), rm().robot());
      EXPECT_EQ(cubeOf(pose.tip, d), r.cube_path[i]);
      for (const auto& o : obs) EXPECT_GE(sampledClearance(pose, rm().robot(), *o), q.options.arm_radius);
      if (i > 0) {
        sum += referenceWeight(rm().lengths(waypoints[i - 1]), rm().lengths(waypoints[i]), q.options.metric,
                               rm().robot().r);
        if (q.options.max_step) {
          SectionOrdinals a = rm().ordinals(waypoints[i - 1]), b = rm().ordinals(waypoints[i]);
          for (int s = 0; s < 3; ++s) {
            EXPECT_LE(std::abs(rm().samples()[a.s[s]].j1 - rm().samples()[b.s[s]].j1), *q.options.max_step);
            EXPECT_LE(std::abs(rm().samples()[a.s[s]].j2 - rm().samples()[b.s[s]].j2), *q.options.max_step);
          }
        }
      }
    }
    EXPECT_NEAR(r.cost, sum, 1e-9);
    EXPECT_EQ(r.cost, pathCost(r.path, rm().robot(), q.options.metric));
    if (q.obstacles.empty()) {
      EXPECT_NEAR(r.cost, bruteForceCost(q, r.cube_path), 1e-9);
      EXPECT_EQ(r.stats.edges_checked, 0u);
      EXPECT_EQ(r.stats.min_clearance, INFINITY);
      return;
    }
    EXPECT_GE(r.cost, bruteForceCost(q, r.cube_path, 0.0) - 1e-9);
    EXPECT_LE(r.cost, bruteForceCost(q, r.cube_path, kSamplingMargin) + 1e-9);
    // Every motion of the answer is clear under sampling, and the reported clearance is below the sampled one.
    double clearance = 1e300;
    for (size_t i = 1; i < waypoints.size(); ++i)
      clearance = std::min(clearance, motionClearanceBySampling(q, waypoints[i - 1], waypoints[i]));
    EXPECT_GT(clearance, 0.0);
    if (waypoints.size() > 1) {
      EXPECT_LE(r.stats.min_clearance, clearance + 1e-12);
      EXPECT_GE(r.stats.min_clearance, clearance - 0.002);
    }
    EXPECT_GE(r.stats.edges_checked, waypoints.size() - 1);
  }

  PlanQuery randomQuery(std::mt19937_64& rng, int spheres, bool point_start) {
    std::uniform_int_distribution<uint32_t> id(0, static_cast<uint32_t>(rm().configurationCount() - 1));
    std::uniform_real_distribution<double> radius(0.03, 0.25), unit(0, 1);
    PlanQuery q;
    if (point_start)
      q.start_point = rm().tip(id(rng));
    else
      q.start_id = id(rng);
    q.goal_point = rm().tip(id(rng));
    for (int k = 0; k < spheres; ++k) q.obstacles.push_back(std::make_shared<Sphere>(rm().tip(id(rng)), radius(rng)));
    q.options.metric = unit(rng) < 0.5 ? Metric::Angles : Metric::Actuator;
    if (unit(rng) < 0.3) q.options.arm_radius = 0.01;
    q.options.timeout_ms = 0;  // no deadline in the tests
    return q;
  }
};

}  // namespace

TEST_F(PlannerTest, MatchesBruteForceWithoutObstacles) {
  std::mt19937_64 rng(101);
  for (int i = 0; i < 120; ++i) {
    PlanQuery q = randomQuery(rng, 0, i % 4 == 3);
    PlanResult r = planner().plan(q);
    SCOPED_TRACE("query " + std::to_string(i));
    checkAnswer(q, r);
  }
}

// The tip tangent by the spec's own formula (docs/spec.md 1: the third column of R(1) = (c sin phi, s sin phi,
// cos phi) in the last section's base frame), not through the planner's helpers.
Eigen::Vector3d referenceTangent(const ArmLengths& l, const RobotDescription& robot) {
  ArmPose pose = forwardKinematics(l, robot);
  const ArcParams& a = pose.arcs[2];
  Eigen::Vector3d local(std::cos(a.theta) * std::sin(a.phi), std::sin(a.theta) * std::sin(a.phi), std::cos(a.phi));
  return pose.section_base[2].R * local;
}
double referenceAngleDeg(const Eigen::Vector3d& t, const Eigen::Vector3d& d) {
  return std::acos(std::clamp(t.dot(d) / (t.norm() * d.norm()), -1.0, 1.0)) * 180.0 / M_PI;
}

TEST_F(PlannerTest, TipTangentIsTheBackboneDirectionAtTheTip) {
  std::mt19937_64 rng(5);
  const RobotDescription& robot = rm().robot();
  for (int i = 0; i < 200; ++i) {
    uint32_t id = static_cast<uint32_t>(rng() % rm().configurationCount());
    ArmPose pose = forwardKinematics(rm().lengths(id), robot);
    const double h = 1e-6;
    Eigen::Vector3d ahead = applyFrame(pose.section_base[2], sectionPoint(pose.arcs[2], robot.L, 1.0));
    Eigen::Vector3d behind = applyFrame(pose.section_base[2], sectionPoint(pose.arcs[2], robot.L, 1.0 - h));
    Eigen::Vector3d fd = (ahead - behind).normalized();
    EXPECT_LT((tipTangent(pose) - fd).norm(), 1e-5);
    EXPECT_LT((tipTangent(pose) - referenceTangent(rm().lengths(id), robot)).norm(), 1e-12);
    EXPECT_LT((tipTangent(rm().samples().pose(rm().ordinals(id))) - tipTangent(pose)).norm(), 1e-12);
  }
}

// With a goal direction the answer is the optimum over the goal layer filtered by the angle (the test's
// own filter), over the answer's cube path; no_path direction_unreachable exactly when no configuration
// of the goal cube is within the angle.
TEST_F(PlannerTest, DirectionGoalsMatchBruteForce) {
  std::mt19937_64 rng(909);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> gauss;
  int ok = 0, unreachable = 0, blocked = 0;
  for (int i = 0; i < 120; ++i) {
    SCOPED_TRACE("query " + std::to_string(i));
    PlanQuery q = randomQuery(rng, i % 3 == 2 ? 2 : 0, i % 4 == 3);
    Eigen::Vector3d d(gauss(rng), gauss(rng), gauss(rng));
    const double tol = std::vector<double>{2, 10, 30, 60, 180}[i % 5];
    if (i % 2 == 0) {  // near some configuration of the goal cube
      IdSpan ids = rm().configsIn(cubeOf(q.goal_point, rm().cubeSize()));
      if (!ids.empty())
        d = referenceTangent(rm().lengths(ids.first[rng() % ids.size()]), rm().robot()) + 0.3 * d.normalized();
    }
    if (i % 7 == 0 && q.start_id) q.goal_point = rm().tip(*q.start_id);  // start and goal in one cube
    q.goal_direction = makeTipDirection(d, tol);
    auto within = [&](uint32_t id) {
      return referenceAngleDeg(referenceTangent(rm().lengths(id), rm().robot()), d) <= tol;
    };
    PlanResult r = planner().plan(q);
    const CubeKey qt = cubeOf(q.goal_point, rm().cubeSize());
    bool any = false, any_free = false;
    for (uint32_t id : rm().configsIn(qt))
      if (within(id)) {
        any = true;
        any_free |= freeConfig(id, q.obstacles, q.options.arm_radius);
      }
    if (rm().configsIn(qt).empty()) {
      EXPECT_EQ(r.reason, PlanReason::GoalOutsideWorkspace);
      continue;
    }
    if (!any) {  // refused: for the direction, unless the start is refused first
      ASSERT_EQ(r.status, PlanStatus::NoPath);
      EXPECT_TRUE(r.reason == PlanReason::DirectionUnreachable || r.reason == PlanReason::StartInCollision ||
                  r.reason == PlanReason::StartOutsideWorkspace)
          << reasonName(r.reason);
      unreachable += r.reason == PlanReason::DirectionUnreachable;
      continue;
    }
    EXPECT_NE(r.reason, PlanReason::DirectionUnreachable);
    if (r.status == PlanStatus::NoPath && r.reason == PlanReason::GoalBlocked) {
      EXPECT_FALSE(any_free);
      ++blocked;
      continue;
    }
    if (r.status != PlanStatus::Ok) continue;  // start-side refusals, covered by the point tests
    ++ok;
    const std::vector<uint32_t> ids = r.path.roadmapIds();
    EXPECT_TRUE(within(ids.back())) << "the last waypoint's tip points within the tolerance";
    EXPECT_EQ(cubeOf(rm().tip(ids.back()), rm().cubeSize()), qt);
    if (q.start_id) {
      EXPECT_EQ(ids.front(), *q.start_id);
    }
    if (q.obstacles.empty()) {
      EXPECT_NEAR(r.cost, bruteForceCost(q, r.cube_path, 0.0, within), 1e-9);
    } else {
      EXPECT_GE(r.cost, bruteForceCost(q, r.cube_path, 0.0, within) - 1e-9);
      EXPECT_LE(r.cost, bruteForceCost(q, r.cube_path, kSamplingMargin, within) + 1e-9);
    }
    if (tol >= 180) {  // every direction: the point query's answer
      PlanQuery p = q;
      p.goal_direction.reset();
      PlanResult plain = planner().plan(p);
      EXPECT_EQ(plain.cost, r.cost);
    }
  }
  EXPECT_GE(ok, 30);
  EXPECT_GE(unreachable, 5);
  std::printf("direction goals: %d ok, %d direction_unreachable, %d goal_blocked\n", ok, unreachable, blocked);
}

TEST_F(PlannerTest, MatchesBruteForceWithObstacles) {
  std::mt19937_64 rng(202);
  int no_path = 0, ok = 0;
  uint64_t rejected = 0;
  for (int i = 0; i < 120; ++i) {
    PlanQuery q = randomQuery(rng, 2 + i % 2, i % 5 == 4);
    PlanResult r = planner().plan(q);
    SCOPED_TRACE("query " + std::to_string(i));
    checkAnswer(q, r);
    no_path += r.status == PlanStatus::NoPath;
    ok += r.status == PlanStatus::Ok;
    rejected += r.stats.edges_rejected;
  }
  std::printf("%d ok, %d no path, %llu motions rejected\n", ok, no_path, static_cast<unsigned long long>(rejected));
  // Motions through obstacles occur on this coarse roadmap and are excluded.
  EXPECT_GT(rejected, 10u);
  // Both outcomes must be exercised for the comparison to mean anything.
  EXPECT_GT(no_path, 5);
  EXPECT_GT(ok, 20);
}

// The same brute force with each sphere replaced by a rotated box, a capsule or a surface cloud.
TEST_F(PlannerTest, MatchesBruteForceWithEachObstacleKind) {
  std::mt19937_64 rng(404);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int kind = 0; kind < 3; ++kind) {
    int no_path = 0, ok = 0;
    for (int i = 0; i < 24; ++i) {
      PlanQuery q = randomQuery(rng, 2 + i % 2, i % 5 == 4);
      for (auto& o : q.obstacles) {
        const Sphere& s = static_cast<const Sphere&>(*o);
        Eigen::Quaterniond rot(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
        Eigen::Vector3d axis = rot.normalized() * Eigen::Vector3d::UnitX();
        if (kind == 0) {
          o = std::make_shared<Box>(s.center(), s.radius() * Eigen::Vector3d(0.9, 0.5, 0.7), rot.normalized());
        } else if (kind == 1) {
          o = std::make_shared<Capsule>(s.center() - 0.8 * s.radius() * axis, s.center() + 0.8 * s.radius() * axis,
                                        0.6 * s.radius());
        } else {
          std::vector<Eigen::Vector3d> pts;
          for (int k = 0; k < 400; ++k) {
            Eigen::Vector3d d(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5);
            pts.push_back(s.center() + s.radius() * d.normalized());
          }
          o = std::make_shared<PointCloud>(pts, 0.15 * s.radius());
        }
      }
      PlanResult r = planner().plan(q);
      SCOPED_TRACE("kind " + std::to_string(kind) + " query " + std::to_string(i));
      checkAnswer(q, r);
      no_path += r.status == PlanStatus::NoPath;
      ok += r.status == PlanStatus::Ok;
    }
    EXPECT_GT(no_path, 1) << "kind " << kind;
    EXPECT_GE(ok, 5) << "kind " << kind;  // answers kept after motions through the obstacles are excluded
  }
}

TEST_F(PlannerTest, ExcludesMotionsThroughObstaclesExactly) {
  // Small spheres on the arm midway through motions of the obstacle-free answer: the waypoints may stay free
  // while their motions collide, so the answer has to change.
  std::mt19937_64 rng(252);
  std::uniform_real_distribution<double> unit(0, 1);
  uint64_t rejected = 0;
  int changed = 0, ok = 0;
  for (int i = 0; i < 24; ++i) {
    PlanQuery q = randomQuery(rng, 0, i % 4 == 3);
    if (i % 3 == 2) q.options.max_step = 4;
    PlanResult free = planner().plan(q);
    if (free.status != PlanStatus::Ok || free.path.size() < 3) continue;
    for (int k = 0; k < 2; ++k) {
      size_t e = 1 + rng() % (free.path.size() - 1);
      ArmLengths a = free.path.waypoints[e - 1].lengths, b = free.path.waypoints[e].lengths, m;
      for (int s = 0; s < 3; ++s)
        for (int c = 0; c < 2; ++c) m[s][c] = 0.5 * (a[s][c] + b[s][c]);
      std::vector<Eigen::Vector3d> pts = backbonePoints(forwardKinematics(m, rm().robot()), rm().robot(), 10);
      q.obstacles.push_back(std::make_shared<Sphere>(pts[10 + rng() % 21], 0.004 + 0.01 * unit(rng)));
    }
    PlanResult r = planner().plan(q);
    SCOPED_TRACE("query " + std::to_string(i));
    checkAnswer(q, r);
    rejected += r.stats.edges_rejected;
    ok += r.status == PlanStatus::Ok;
    changed += r.status == PlanStatus::Ok && r.cost > free.cost;
  }
  std::printf("%d ok, %d costlier than without obstacles, %llu motions rejected\n", ok, changed,
              static_cast<unsigned long long>(rejected));
  EXPECT_GT(rejected, 12u);
  EXPECT_GT(changed, 5);
}

TEST_F(PlannerTest, BigObstacleBesideTheArmMatchesBruteForce) {
  // The worst case of the lazy search: a large sphere grazing the arm midway through a motion of the
  // obstacle-free answer, so that most motions between the free configurations around it collide and the
  // search rejects many of them (each end's part distances computed once and shared by its motions).
  std::mt19937_64 rng(707);
  std::uniform_real_distribution<double> unit(0, 1), centred(-1, 1);
  uint64_t rejected = 0, checked = 0;
  int ok = 0, heavy = 0;
  for (int i = 0; i < 10; ++i) {
    PlanQuery q = randomQuery(rng, 0, false);
    PlanResult free = planner().plan(q);
    if (free.status != PlanStatus::Ok || free.path.size() < 3) continue;
    size_t e = 1 + rng() % (free.path.size() - 1);
    ArmLengths m = interpolateLengths(free.path.waypoints[e - 1].lengths, free.path.waypoints[e].lengths, 0.5);
    std::vector<Eigen::Vector3d> pts = backbonePoints(forwardKinematics(m, rm().robot()), rm().robot(), 10);
    const Eigen::Vector3d p = pts[10 + rng() % 21];
    const double radius = 0.08 + 0.1 * unit(rng);
    Eigen::Vector3d dir(centred(rng), centred(rng), centred(rng));
    const double gap = q.options.arm_radius + 0.001 * unit(rng) - 0.0005;
    q.obstacles.push_back(std::make_shared<Sphere>(p + dir.normalized() * (radius + gap), radius));
    PlanResult r = planner().plan(q);
    SCOPED_TRACE("query " + std::to_string(i));
    checkAnswer(q, r);
    rejected += r.stats.edges_rejected;
    checked += r.stats.edges_checked;
    ok += r.status == PlanStatus::Ok;
    heavy += r.stats.edges_rejected >= 20;
  }
  std::printf("%d ok, %d with >= 20 rejections, %llu of %llu motions rejected\n", ok, heavy,
              static_cast<unsigned long long>(rejected), static_cast<unsigned long long>(checked));
  EXPECT_GE(ok, 3);
  EXPECT_GE(heavy, 1);
  EXPECT_GT(rejected, 50u);
}

// A query whose obstacle-free answer is hemmed in: big spheres grazing the arm at points of the answer's
// motions, on both sides, so that nearly every motion between the free configurations around them collides.
PlanQuery hemmedIn(const Planner& planner, const PlanResult& free, PlanQuery q, std::mt19937_64& rng, int spheres) {
  std::uniform_real_distribution<double> unit(0, 1), centred(-1, 1);
  for (int k = 0; k < spheres; ++k) {
    size_t e = 1 + rng() % (free.path.size() - 1);
    ArmLengths m = interpolateLengths(free.path.waypoints[e - 1].lengths, free.path.waypoints[e].lengths, unit(rng));
    std::vector<Eigen::Vector3d> pts =
        backbonePoints(forwardKinematics(m, planner.roadmap().robot()), planner.roadmap().robot(), 10);
    const Eigen::Vector3d p = pts[10 + rng() % 21];
    const double radius = 0.12 + 0.15 * unit(rng);
    Eigen::Vector3d dir(centred(rng), centred(rng), centred(rng));
    const double gap = q.options.arm_radius + 0.002 * unit(rng) - 0.001;
    q.obstacles.push_back(std::make_shared<Sphere>(p + dir.normalized() * (radius + gap), radius));
  }
  return q;
}

TEST_F(PlannerTest, HemmedInByBigObstaclesMatchesBruteForce) {
  // The worst cases of the lazy search on this roadmap: many refusals into the same targets, refused
  // targets given their cheapest clear source at once, incumbents certified backwards along the way.
  std::mt19937_64 rng(909);
  uint64_t rejected = 0;
  int ok = 0, heavy = 0;
  for (int i = 0; i < 8; ++i) {
    PlanQuery base = randomQuery(rng, 0, i % 4 == 3);
    PlanResult free = planner().plan(base);
    if (free.status != PlanStatus::Ok || free.path.size() < 3) continue;
    PlanQuery q = hemmedIn(planner(), free, base, rng, 1 + i % 2);
    PlanResult r = planner().plan(q);
    SCOPED_TRACE("query " + std::to_string(i));
    checkAnswer(q, r);
    EXPECT_FALSE(r.deadline_hit);
    // The same answer with one thread (the verdicts do not depend on the order of the relaxation's work).
    PlanResult one = fx->planner1->plan(q);
    EXPECT_EQ(one.status, r.status);
    EXPECT_EQ(one.cost, r.cost);
    EXPECT_EQ(one.path.roadmapIds(), r.path.roadmapIds());
    EXPECT_EQ(one.stats.edges_checked, r.stats.edges_checked);
    rejected += r.stats.edges_rejected;
    ok += r.status == PlanStatus::Ok;
    heavy += r.stats.edges_rejected >= 100;
  }
  std::printf("%d ok, %d with >= 100 rejections, %llu motions rejected\n", ok, heavy,
              static_cast<unsigned long long>(rejected));
  EXPECT_GE(ok, 2);
  EXPECT_GE(heavy, 1);
}

TEST_F(PlannerTest, PastTheDeadlineTheAnswerIsACertifiedPathOrATimeout) {
  // Hard queries with ever shorter deadlines: each answer is a timeout, the exact answer (finished in time),
  // or a path cut short by the deadline (docs/spec.md 12.1) that is complete, certified clear under dense
  // sampling, and costs no less than the optimum.
  std::mt19937_64 rng(919);
  int cut = 0, answers = 0;
  for (int i = 0; i < 24; ++i) {
    PlanQuery base = randomQuery(rng, 0, false);
    PlanResult free = planner().plan(base);
    if (free.status != PlanStatus::Ok || free.path.size() < 3) continue;
    PlanQuery q = hemmedIn(planner(), free, base, rng, 2);
    PlanResult exact = planner().plan(q);
    if (exact.status != PlanStatus::Ok) continue;
    for (double fraction : {0.95, 0.9, 0.8, 0.7, 0.6, 0.5, 0.3, 0.1}) {
      PlanResult r = planner().plan(q, Deadline::afterMs(fraction * exact.stats.time_ms));
      SCOPED_TRACE("query " + std::to_string(i) + " fraction " + std::to_string(fraction));
      ++answers;
      if (r.status == PlanStatus::Timeout) continue;
      ASSERT_EQ(r.status, PlanStatus::Ok);
      const std::vector<uint32_t> ids = r.path.roadmapIds();
      if (!r.deadline_hit) {
        EXPECT_EQ(r.cost, exact.cost);
        EXPECT_EQ(ids, exact.path.roadmapIds());
        continue;
      }
      ++cut;
      EXPECT_GE(r.cost, exact.cost - 1e-12);
      EXPECT_EQ(r.cost, pathCost(r.path, rm().robot(), q.options.metric));
      ASSERT_EQ(ids.size(), r.cube_path.size());
      EXPECT_EQ(ids.front(), *q.start_id);
      for (size_t k = 0; k < ids.size(); ++k) EXPECT_EQ(cubeOf(rm().tip(ids[k]), rm().cubeSize()), r.cube_path[k]);
      double clearance = 1e300;
      for (size_t k = 1; k < ids.size(); ++k)
        clearance = std::min(clearance, motionClearanceBySampling(q, ids[k - 1], ids[k]));
      EXPECT_GT(clearance, 0.0);
      EXPECT_LE(r.stats.min_clearance, clearance + 1e-12);
      EXPECT_GT(r.stats.min_clearance, 0.0);
    }
  }
  std::printf("%d answers under shorter deadlines, %d cut short with a certified path\n", answers, cut);
  EXPECT_GE(answers, 10);
}

TEST_F(PlannerTest, AWorkBudgetAnswersACertifiedIncumbentNoCheaperThanTheOptimum) {
  // Hard queries with a budget of motion checks far below what the exact answer needs: the answer is a
  // complete certified path that costs no less than the optimum, found with fewer checks; a budget above
  // the exact answer's work changes nothing.
  std::mt19937_64 rng(929);
  int cut = 0;
  for (int i = 0; i < 16; ++i) {
    PlanQuery base = randomQuery(rng, 0, false);
    PlanResult free = planner().plan(base);
    if (free.status != PlanStatus::Ok || free.path.size() < 3) continue;
    PlanQuery q = hemmedIn(planner(), free, base, rng, 2);
    PlanResult exact = planner().plan(q);
    if (exact.status != PlanStatus::Ok || exact.stats.edges_checked < 40) continue;
    SCOPED_TRACE("query " + std::to_string(i));
    PlanQuery roomy = q;
    roomy.options.incumbent_after_checks = exact.stats.edges_checked + 1;
    PlanResult same = planner().plan(roomy);
    EXPECT_FALSE(same.deadline_hit);
    EXPECT_EQ(same.cost, exact.cost);
    EXPECT_EQ(same.path.roadmapIds(), exact.path.roadmapIds());
    PlanQuery tight = q;
    tight.options.incumbent_after_checks = exact.stats.edges_checked / 8;
    PlanResult r = planner().plan(tight);
    ASSERT_EQ(r.status, PlanStatus::Ok);
    if (!r.deadline_hit) continue;  // no incumbent before the optimum was proven
    ++cut;
    EXPECT_LT(r.stats.edges_checked, exact.stats.edges_checked);
    EXPECT_GE(r.cost, exact.cost - 1e-12);
    EXPECT_EQ(r.cost, pathCost(r.path, rm().robot(), q.options.metric));
    const std::vector<uint32_t> ids = r.path.roadmapIds();
    ASSERT_EQ(ids.size(), r.cube_path.size());
    EXPECT_EQ(ids.front(), *q.start_id);
    for (size_t k = 0; k < ids.size(); ++k) EXPECT_EQ(cubeOf(rm().tip(ids[k]), rm().cubeSize()), r.cube_path[k]);
    for (size_t k = 1; k < ids.size(); ++k) EXPECT_GT(motionClearanceBySampling(q, ids[k - 1], ids[k]), 0.0);
  }
  std::printf("%d answers stopped at an incumbent by the work budget\n", cut);
  EXPECT_GE(cut, 1);
}

TEST_F(PlannerTest, MaxStepMatchesBruteForce) {
  std::mt19937_64 rng(303);
  for (int i = 0; i < 40; ++i) {
    PlanQuery q = randomQuery(rng, 0, false);
    q.options.max_step = 1 + i % 3;
    PlanResult r = planner().plan(q);
    SCOPED_TRACE("query " + std::to_string(i));
    checkAnswer(q, r);
  }
}

TEST_F(PlannerTest, PrunedRelaxationEqualsAllPairsBitwise) {
  std::mt19937_64 rng(404);
  uint64_t pruned = 0, plain = 0;
  const Planner reference(fx->rm, fx->pool2.get(), relaxLayerAllPairs);
  for (int i = 0; i < 60; ++i) {
    PlanQuery q = randomQuery(rng, i % 3, i % 4 == 0);
    if (i % 5 == 0) q.options.max_step = 2;
    PlanResult a = planner().plan(q);
    PlanResult b = reference.plan(q);
    ASSERT_EQ(a.status, b.status);
    EXPECT_EQ(a.cost, b.cost);
    EXPECT_EQ(a.path.roadmapIds(), b.path.roadmapIds());
    if (!q.options.max_step) {  // the plain loop counts every pair only without max_step
      pruned += a.stats.relaxations;
      plain += b.stats.relaxations;
    }
  }
  // The tiled search counts every pair its float screen sees (whole 16 x 32 tiles, padding included), so on
  // these small layers it may count more than the plain loop; what it saves is measured by bench/relax-bench.
  EXPECT_GT(pruned, 0u);
  EXPECT_GT(plain, 0u);
}

TEST_F(PlannerTest, SameAnswerWithOneAndTwoThreads) {
  std::mt19937_64 rng(505);
  for (int i = 0; i < 40; ++i) {
    PlanQuery q = randomQuery(rng, i % 3, i % 3 == 0);
    PlanResult a = fx->planner->plan(q), b = fx->planner1->plan(q);
    ASSERT_EQ(a.status, b.status);
    EXPECT_EQ(a.cost, b.cost);
    EXPECT_EQ(a.path.roadmapIds(), b.path.roadmapIds());
    EXPECT_EQ(a.cube_path, b.cube_path);
    EXPECT_EQ(a.stats.relaxations, b.stats.relaxations);
  }
}

TEST_F(PlannerTest, GoalOutsideWorkspaceAndStartInCollision) {
  PlanQuery q;
  q.start_id = 0;
  q.goal_point = {5.0, 0, 0};
  EXPECT_EQ(planner().plan(q).reason, PlanReason::GoalOutsideWorkspace);
  q.goal_point = rm().tip(1234);
  q.obstacles.push_back(std::make_shared<Sphere>(rm().tip(0), 0.05));
  EXPECT_EQ(planner().plan(q).reason, PlanReason::StartInCollision);
  q.obstacles = {std::make_shared<Sphere>(rm().tip(1234), 0.12)};
  PlanResult r = planner().plan(q);
  if (freeConfig(0, q.obstacles, 0)) {
    EXPECT_EQ(r.reason, PlanReason::GoalBlocked);
  }
}

TEST_F(PlannerTest, DeadlineStopsTheQuery) {
  PlanQuery q;
  q.start_id = 7;
  q.goal_point = rm().tip(static_cast<uint32_t>(rm().configurationCount() - 7));
  q.options.timeout_ms = 1e-6;
  EXPECT_EQ(planner().plan(q).status, PlanStatus::Timeout);
}

TEST(Obstacles, ExactArcDistanceAgreesWithDenseSampling) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> th(-M_PI, M_PI), ph(0.0, 1.03 * M_PI), x(-0.3, 0.3);
  RobotDescription robot;
  for (int i = 0; i < 3000; ++i) {
    ArcParams arc{th(rng), i % 50 == 0 ? 0.0 : ph(rng)};
    Frame base;
    base.R = Eigen::AngleAxisd(th(rng), Eigen::Vector3d(x(rng), x(rng), x(rng) + 0.5).normalized()).toRotationMatrix();
    base.p = {x(rng), x(rng), x(rng)};
    Eigen::Vector3d q(x(rng), x(rng), x(rng));
    if (i % 7 == 0)  // on or near the arc
      q = applyFrame(base, sectionPoint(arc, robot.L, std::uniform_real_distribution<double>(0, 1)(rng))) +
          Eigen::Vector3d(x(rng), x(rng), x(rng)) * 0.01;
    double exact = pointToArcDistance(q, base, arc, robot.L);
    double sampled = 1e300;
    const int n = 20000;
    for (int k = 0; k <= n; ++k)
      sampled = std::min(sampled, (applyFrame(base, sectionPoint(arc, robot.L, double(k) / n)) - q).norm());
    ASSERT_LE(exact, sampled + 1e-12) << i;
    ASSERT_GE(exact, sampled - robot.L / n) << i;  // sampling misses at most half a step
  }
}

TEST_F(PlannerTest, IkBaselineReachesNearbyGoalsAndStaysOnTheRobot) {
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
        ASSERT_GE(robot.ellipse(s[0], s[1]), -1e-12);
        for (double v : s) {
          ASSERT_GE(v, disc.length_min - 1e-15);
          ASSERT_LE(v, disc.length_max + 1e-15);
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
TEST_F(PlannerTest, IkBaselineKeepsTheDirectionOrSaysItMissed) {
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

TEST_F(PlannerTest, IkBaselineReportsCollisionsHonestly) {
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
        ArmLengths l;
        for (int s = 0; s < 3; ++s)
          for (int c = 0; c < 2; ++c) l[s][c] = a[s][c] + (b[s][c] - a[s][c]) * t / 20;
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

TEST_F(PlannerTest, IkVerdictCoversTheMotionBetweenIterates) {
  // Wide steps, and a small sphere on the tip midway through the widest one: every iterate is free, the
  // motion is not. Without penalty the obstacle does not change the iterates.
  const RobotDescription& robot = rm().robot();
  Discretization disc = rm().record().disc;
  ArmLengths start{{{0.03, 0.0}, {0.02, -0.01}, {0, 0}}}, other{{{-0.03, 0.0}, {0, 0.02}, {0.01, 0}}};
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
    ArmLengths m;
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

TEST(Obstacles, CollisionCheckAgreesWithDenseSamplingIncludingJoints) {
  RobotDescription robot;
  robot.sigma = 0.03;  // straight joint segments between sections
  robot.gamma = 0.4;
  SampleSet samples(robot, Discretization{});
  std::mt19937_64 rng(21);
  std::uniform_int_distribution<int> s(0, samples.size() - 1);
  std::uniform_real_distribution<double> x(-0.4, 0.4), r(0.005, 0.1);
  int hits = 0, misses = 0;
  for (int i = 0; i < 3000; ++i) {
    SectionOrdinals o{{s(rng), s(rng), s(rng)}};
    ArmPose pose = forwardKinematics(samples.lengths(o), robot);
    Eigen::Vector3d c(x(rng), x(rng), x(rng) + 0.1);
    if (i % 3 == 0) {  // next to a joint segment (each joint in turn), where only the segment can touch
      const Frame& e = pose.section_end[(i / 3) % 3];
      c = e.p + 0.5 * robot.sigma * e.R.col(2) + Eigen::Vector3d(x(rng), x(rng), x(rng)) * 0.05;
    }
    Sphere sphere(c, r(rng));
    double clearance = 1e300;
    const int n = 2000;
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j <= n; ++j)
        clearance = std::min(clearance, sphere.distanceToPoint(applyFrame(
                                            pose.section_base[k], sectionPoint(pose.arcs[k], robot.L, double(j) / n))));
      const Frame& e = pose.section_end[k];
      for (int j = 0; j <= n; ++j)
        clearance = std::min(clearance, sphere.distanceToPoint(e.p + robot.sigma * double(j) / n * e.R.col(2)));
    }
    ObstacleList obs = {std::make_shared<Sphere>(sphere)};
    bool exact = inCollision(pose, robot, obs, 0.0);
    if (clearance < -1e-9) {
      EXPECT_TRUE(exact) << i;
      ++hits;
    } else if (clearance > robot.L / n) {
      EXPECT_FALSE(exact) << i;
      ++misses;
    }
  }
  EXPECT_GT(hits, 200);
  EXPECT_GT(misses, 200);
}

TEST(Obstacles, SectionFramesChainThroughTheJoints) {
  // With sigma and gamma the next section starts sigma along the previous tip's z axis,
  // turned by gamma about it.
  RobotDescription robot;
  robot.sigma = 0.02;
  robot.gamma = 0.7;
  ArmLengths l = {{{0.01, -0.02}, {0.02, 0.005}, {-0.01, 0.0}}};
  ArmPose pose = forwardKinematics(l, robot);
  for (int i = 0; i + 1 < 3; ++i) {
    const Frame& end = pose.section_end[i];
    const Frame& next = pose.section_base[i + 1];
    EXPECT_LT((next.p - (end.p + robot.sigma * end.R.col(2))).norm(), 1e-15);
    Eigen::Matrix3d rz = Eigen::AngleAxisd(robot.gamma, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_LT((next.R - end.R * rz).norm(), 1e-14);
  }
}
