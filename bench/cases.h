// The seeded benchmark cases of docs/spec.md 9, drawn the same way on every platform
// (plain 64-bit generator, no implementation-defined distributions).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "roadmap/search/planner.h"

namespace roadmap::bench {

struct SphereSpec {
  Eigen::Vector3d center;
  double radius;
};

struct BenchCase {
  uint32_t start_id = 0;
  uint32_t goal_id = 0;  // the goal point is this configuration's tip
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  std::vector<SphereSpec> spheres;
};

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : s_(seed) {}
  uint64_t next() {
    uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  uint64_t below(uint64_t n) { return next() % n; }  // bias < n / 2^64
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

 private:
  uint64_t s_;
};

// Start and goal from uniformly drawn configurations; with obstacles, 2 or 3 spheres centred
// on tips of uniformly drawn configurations with radii uniform in [0.03, 0.25] m, drawn again
// while the start configuration collides.
std::vector<BenchCase> drawCases(const Planner& planner, size_t count, bool obstacles, uint64_t seed);
ObstacleList obstaclesOf(const BenchCase& c);

}  // namespace roadmap::bench
