// The planner's cached purge (collision_purge.h) against inCollision on the whole pose for arms of 1, 2, 4 and 5
// sections of their own geometry (joints on some sections), every obstacle kind, with and without arm radius.
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <tuple>

#include "collision_purge.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/model/cube.h"
#include "test_arms.h"

using namespace roadmap;

namespace {

struct Rng {
  std::mt19937_64 gen;
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(gen); }
  Eigen::Vector3d vec(double r) { return {uniform(-r, r), uniform(-r, r), uniform(-r, r)}; }
};

// Obstacles of one kind around points of the workspace, sized with the arm's reach (near, touching or through it).
ObstacleList scene(Rng& rng, const std::vector<Eigen::Vector3d>& tips, int kind, double scale) {
  ObstacleList out;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d c = rng.uniform(0.3, 1.0) * tips[rng.gen() % tips.size()] + rng.vec(0.05 * scale);
    if (kind == 0) out.push_back(std::make_shared<Sphere>(c, rng.uniform(0.01, 0.06) * scale));
    if (kind == 1) {
      const Eigen::Quaterniond q =
          Eigen::Quaterniond(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))
              .normalized();
      const Eigen::Vector3d half(rng.uniform(0.005, 0.05), rng.uniform(0.005, 0.05), rng.uniform(0.005, 0.05));
      out.push_back(std::make_shared<Box>(c, half * scale, q));
    }
    if (kind == 2) {
      const Eigen::Vector3d b = k == 0 ? c : Eigen::Vector3d(c + rng.vec(0.06 * scale));  // one degenerate capsule
      out.push_back(std::make_shared<Capsule>(c, b, rng.uniform(0.005, 0.04) * scale));
    }
    if (kind == 3) {
      std::vector<Eigen::Vector3d> pts;
      const double R = rng.uniform(0.02, 0.08) * scale;
      for (int i = 0; i < 300; ++i) pts.push_back(c + R * rng.vec(1).normalized());  // a hollow shell
      out.push_back(std::make_shared<PointCloud>(pts, rng.uniform(0.002, 0.01) * scale));
    }
  }
  return out;
}

class SectionsCollisionPurge : public ::testing::TestWithParam<int> {};

}  // namespace

TEST_P(SectionsCollisionPurge, VerdictsEqualInCollisionOnTheWholePose) {
  const int n = GetParam();
  const int samples = n == 1 ? 16 : n == 2 ? 10 : n == 4 ? 5 : 4;
  const roadmap::testing::TestArm arm = roadmap::testing::testArm(n, samples, 0.03);
  const RobotDescription& robot = arm.robot;
  double reach = 0;
  for (const SectionGeometry& s : robot.sections) reach += s.L + s.sigma;
  const SampleSet samples_set(robot, arm.disc);
  // The configurations grouped by tip cube, in increasing id order (as the store keeps them).
  std::map<std::tuple<int, int, int>, std::vector<uint32_t>> cubes;
  std::vector<Eigen::Vector3d> tips;
  for (uint32_t id = 0; id < samples_set.configurationCount(); ++id) {
    const Eigen::Vector3d tip = samples_set.tip(samples_set.decode(id));
    const CubeKey k = cubeOf(tip, arm.disc.cube_size);
    cubes[{k.x, k.y, k.z}].push_back(id);
    if (id % 7 == 0) tips.push_back(tip);
  }
  Rng rng{std::mt19937_64(17 + n)};
  uint64_t collide = 0, clear = 0;
  for (int trial = 0; trial < 16; ++trial) {
    const int kind = trial % 4;
    const double arm_radius = trial < 8 ? 0.0 : 0.004;
    const ObstacleList obstacles = scene(rng, tips, kind, reach / 0.45);
    CollisionPurge purge(samples_set, robot, obstacles, arm_radius);
    for (const auto& [key, ids] : cubes) {
      const CubeKey k{std::get<0>(key), std::get<1>(key), std::get<2>(key)};
      const auto near = purge.nearCube(cubeCenter(k, arm.disc.cube_size), 0.5 * arm.disc.cube_size);
      std::vector<char> hit(ids.size());
      purge.verdicts(ids.data(), ids.size(), near, hit.data());
      for (size_t i = 0; i < ids.size(); ++i) {
        const bool expected = inCollision(forwardKinematics(samples_set.lengths(samples_set.decode(ids[i])), robot),
                                          robot, obstacles, arm_radius);
        ASSERT_EQ(static_cast<bool>(hit[i]), expected) << "kind " << kind << " id " << ids[i];
        ++(expected ? collide : clear);
      }
    }
  }
  std::printf("%d sections: %llu colliding, %llu clear\n", n, static_cast<unsigned long long>(collide),
              static_cast<unsigned long long>(clear));
  // Both verdicts occur often enough for the comparison to mean something.
  EXPECT_GT(collide, (collide + clear) / 50);
  EXPECT_GT(clear, (collide + clear) / 50);
}

INSTANTIATE_TEST_SUITE_P(Arms, SectionsCollisionPurge, ::testing::Values(1, 2, 4, 5),
                         [](const ::testing::TestParamInfo<int>& p) { return std::to_string(p.param) + "Sections"; });
