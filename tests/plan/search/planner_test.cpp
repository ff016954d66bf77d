// The planner against independent brute force on small roadmaps.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <queue>
#include <random>
#include <set>

#include "arm_references.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/motion/motion_check.h"
#include "roadmap/search/planner.h"
#include "small_roadmap.h"

using namespace roadmap;

namespace {

using roadmap::testing::referenceAngleDeg;
using roadmap::testing::referenceTangent;
using roadmap::testing::referenceWeight;
using roadmap::testing::sampledClearance;

class PlannerTest : public roadmap::testing::SmallRoadmapTest<> {
 protected:
  std::optional<std::pair<PlanQuery, PlanResult>> hardQuery(std::mt19937_64& rng);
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
      ArmPose pose = forwardKinematics(roadmap::testing::lengthsAlong(a, b, k, n), robot);
      for (const auto& o : q.obstacles)
        for (int s = 0; s < 3; ++s)
          best = std::min(
              best, o->distanceToArc(pose.section_base[s], pose.arcs[s], robot.sections[0].L) - q.options.arm_radius);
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
      p.arcs[s] = arcFromLengths(p.lengths[s][0], p.lengths[s][1], rm().robot().sections[0].r);
      p.j[2 * s] = rm().samples().section(s)[o.s[s]].j1;
      p.j[2 * s + 1] = rm().samples().section(s)[o.s[s]].j2;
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
                               rm().robot().sections[0].r);
        if (q.options.max_step) {
          SectionOrdinals a = rm().ordinals(waypoints[i - 1]), b = rm().ordinals(waypoints[i]);
          for (int s = 0; s < 3; ++s) {
            EXPECT_LE(std::abs(rm().samples().section(s)[a.s[s]].j1 - rm().samples().section(s)[b.s[s]].j1),
                      *q.options.max_step);
            EXPECT_LE(std::abs(rm().samples().section(s)[a.s[s]].j2 - rm().samples().section(s)[b.s[s]].j2),
                      *q.options.max_step);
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

TEST_F(PlannerTest, TipTangentIsTheBackboneDirectionAtTheTip) {
  std::mt19937_64 rng(5);
  const RobotDescription& robot = rm().robot();
  for (int i = 0; i < 200; ++i) {
    uint32_t id = static_cast<uint32_t>(rng() % rm().configurationCount());
    ArmPose pose = forwardKinematics(rm().lengths(id), robot);
    const double h = 1e-6;
    Eigen::Vector3d ahead = applyFrame(pose.section_base[2], sectionPoint(pose.arcs[2], robot.sections[0].L, 1.0));
    Eigen::Vector3d behind = applyFrame(pose.section_base[2], sectionPoint(pose.arcs[2], robot.sections[0].L, 1.0 - h));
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

namespace {

// A random query whose free path has three waypoints or more, hemmed in by two big spheres, with its exact
// answer; nullopt when either has no path.
std::optional<std::pair<PlanQuery, PlanResult>> PlannerTest::hardQuery(std::mt19937_64& rng) {
  PlanQuery base = randomQuery(rng, 0, false);
  PlanResult free = planner().plan(base);
  if (free.status != PlanStatus::Ok || free.path.size() < 3) return std::nullopt;
  PlanQuery q = hemmedIn(planner(), free, base, rng, 2);
  PlanResult exact = planner().plan(q);
  if (exact.status != PlanStatus::Ok) return std::nullopt;
  return std::make_pair(q, exact);
}

}  // namespace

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
    PlanResult one = fixture().planner1.plan(q);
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
    auto hard = hardQuery(rng);
    if (!hard) continue;
    const auto& [q, exact] = *hard;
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
    auto hard = hardQuery(rng);
    if (!hard || hard->second.stats.edges_checked < 40) continue;
    const auto& [q, exact] = *hard;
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
  const Planner reference(fixture().rm, &fixture().pool2, relaxLayerAllPairs);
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
    PlanResult a = fixture().planner.plan(q), b = fixture().planner1.plan(q);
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
