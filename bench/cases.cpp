#include "cases.h"

namespace roadmap::bench {

ObstacleList obstaclesOf(const BenchCase& c) {
  ObstacleList out;
  for (const SphereSpec& s : c.spheres) out.push_back(std::make_shared<Sphere>(s.center, s.radius));
  return out;
}

std::vector<BenchCase> drawCases(const Planner& planner, size_t count, bool obstacles, uint64_t seed) {
  const Roadmap& rm = planner.roadmap();
  SplitMix64 rng(seed * 2 + (obstacles ? 1 : 0));
  std::vector<BenchCase> cases;
  while (cases.size() < count) {
    BenchCase c;
    c.start_id = static_cast<uint32_t>(rng.below(rm.configurationCount()));
    c.goal_id = static_cast<uint32_t>(rng.below(rm.configurationCount()));
    c.goal = rm.tip(c.goal_id);
    if (obstacles) {
      int n = 2 + static_cast<int>(rng.below(2));
      for (int k = 0; k < n; ++k) {
        uint32_t at = static_cast<uint32_t>(rng.below(rm.configurationCount()));
        c.spheres.push_back({rm.tip(at), 0.03 + 0.22 * rng.unit()});
      }
      if (planner.collides(c.start_id, obstaclesOf(c), 0.0)) continue;
    }
    cases.push_back(c);
  }
  return cases;
}

}  // namespace roadmap::bench
