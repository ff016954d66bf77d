// The planner's cached purge (collision_purge.h) against inCollision on the full pose, configuration by
// configuration, for every obstacle kind, with and without joints and arm radius.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <tuple>

#include "arm_setup.h"
#include "collision_purge.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/model/cube.h"

using namespace roadmap;

namespace {

struct Rng {
  std::mt19937_64 gen;
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(gen); }
  Eigen::Vector3d vec(double r) { return {uniform(-r, r), uniform(-r, r), uniform(-r, r)}; }
};

// Obstacles of every kind around points of the arm's workspace (near, touching or through the arm).
ObstacleList scene(Rng& rng, const std::vector<Eigen::Vector3d>& tips, int kind) {
  ObstacleList out;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d c = 0.6 * tips[rng.gen() % tips.size()] + rng.vec(0.05);
    if (kind == 0) out.push_back(std::make_shared<Sphere>(c, rng.uniform(0.01, 0.06)));
    if (kind == 1) {
      Eigen::Quaterniond q =
          Eigen::Quaterniond(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))
              .normalized();
      out.push_back(std::make_shared<Box>(
          c, Eigen::Vector3d(rng.uniform(0.005, 0.05), rng.uniform(0.005, 0.05), rng.uniform(0.005, 0.05)), q));
    }
    if (kind == 2) {
      Eigen::Vector3d b = k == 0 ? c : Eigen::Vector3d(c + rng.vec(0.06));  // one degenerate capsule
      out.push_back(std::make_shared<Capsule>(c, b, rng.uniform(0.005, 0.04)));
    }
    if (kind == 3) {
      std::vector<Eigen::Vector3d> pts;
      const double R = rng.uniform(0.02, 0.08);
      for (int i = 0; i < 400; ++i) pts.push_back(c + R * rng.vec(1).normalized());  // a hollow shell
      out.push_back(std::make_shared<PointCloud>(pts, rng.uniform(0.002, 0.01)));
    }
  }
  if (kind == 3) out.push_back(std::make_shared<PointCloud>(std::vector<Eigen::Vector3d>{}, 0.01));
  return out;
}

}  // namespace

TEST(CollisionPurge, VerdictsEqualInCollisionOnTheWholePose) {
  Discretization disc;
  setSamples(disc, 9);
  disc.cube_size = 0.02;
  RobotDescription plain, jointed;
  eachSection(jointed, [](SectionGeometry& s) { s.sigma = 0.02; });
  eachSection(jointed, [](SectionGeometry& s) { s.gamma = 0.4; });
  Rng rng{std::mt19937_64(17)};
  int collide = 0, clear = 0;
  for (const RobotDescription& robot : {plain, jointed}) {
    SampleSet samples(robot, disc);
    // The configurations grouped by tip cube, in increasing id order (as the store keeps them).
    std::map<std::tuple<int, int, int>, std::vector<uint32_t>> cubes;
    std::vector<Eigen::Vector3d> tips;
    for (uint32_t id = 0; id < samples.configurationCount(); ++id) {
      Eigen::Vector3d tip = samples.tip(samples.decode(id));
      CubeKey k = cubeOf(tip, disc.cube_size);
      cubes[{k.x, k.y, k.z}].push_back(id);
      if (id % 97 == 0) tips.push_back(tip);
    }
    for (int trial = 0; trial < 8; ++trial) {
      const int kind = trial % 4;
      const double arm_radius = trial < 4 ? 0.0 : 0.006;
      ObstacleList obstacles = scene(rng, tips, kind);
      CollisionPurge purge(samples, robot, obstacles, arm_radius);
      for (const auto& [key, ids] : cubes) {
        if (rng.gen() % 3) continue;  // a third of the cubes keeps the test quick
        CubeKey k{std::get<0>(key), std::get<1>(key), std::get<2>(key)};
        auto near = purge.nearCube(cubeCenter(k, disc.cube_size), 0.5 * disc.cube_size);
        std::vector<char> hit(ids.size());
        purge.verdicts(ids.data(), ids.size(), near, hit.data());
        for (size_t i = 0; i < ids.size(); ++i) {
          bool expected = inCollision(samples.pose(samples.decode(ids[i])), robot, obstacles, arm_radius);
          ASSERT_EQ(static_cast<bool>(hit[i]), expected) << "kind " << kind << " id " << ids[i];
          ++(expected ? collide : clear);
        }
      }
    }
  }
  // Both verdicts occur often enough for the comparison to mean something.
  EXPECT_GT(collide, 20000);
  EXPECT_GT(clear, 20000);
}
