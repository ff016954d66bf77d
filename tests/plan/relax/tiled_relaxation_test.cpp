// The tiled relaxation against the plain all-pairs loop on synthetic layers built to hit
// its edge cases: exact ties (duplicate sources and costs), near ties below float
// resolution (the float screen must hand them to the double recheck), thetas on both sides
// of +-pi, infinite costs and costs beyond float range, empty layers, both metrics, with and without max_step, and
// layer sizes around the tile (16) and block (32) sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <optional>
#include <random>

#include "random_layers.h"
#include "roadmap/relax/layered_relaxation.h"

using namespace roadmap;
using roadmap::testing::expectBitwiseEqual;
using roadmap::testing::randomCosts;
using roadmap::testing::randomLayer;

namespace {

// An independent brute force: every pair, one at a time, the weight written out as docs/spec.md 4.5
// defines it (difference, thetas wrapped into (-pi, pi], squares summed in coordinate order,
// sqrt), a strict comparison so that ties keep the lowest source index.
RelaxationOutput bruteForce(const LayerPoints& sources, const std::vector<double>& cost, const LayerPoints& targets,
                            Metric metric, std::optional<int> max_step) {
  return roadmap::testing::bruteForceRelaxation(
      sources, cost, targets, max_step, [metric](const Feature& a, const Feature& b) {
        double sum = 0;
        for (int k = 0; k < 6; ++k) {
          const double d = a.v[k] - b.v[k];
          const double x = metric == Metric::Angles && k % 2 == 0 ? roadmap::testing::wrapAngle(d) : d;
          sum += x * x;
        }
        return sum;
      });
}

// One relaxation step: sources with their costs, targets partly on top of them, a control on one thread or on
// the pool; with_steps, a max_step of 1 to 3.
struct Case {
  LayerPoints sources;
  std::vector<double> cost;
  LayerPoints targets;
  RelaxationControl control;
};
Case randomCase(std::mt19937_64& rng, size_t ns, size_t nt, Metric metric, bool with_steps, ThreadPool* pool) {
  Case c;
  c.sources = randomLayer(rng, ns, metric, nullptr);
  c.cost = randomCosts(rng, c.sources);
  c.targets = randomLayer(rng, nt, metric, &c.sources);
  c.control.metric = metric;
  if (with_steps) c.control.max_step = 1 + static_cast<int>(rng() % 3);
  c.control.pool = pool;
  return c;
}

}  // namespace

// The library's all-pairs reference is vectorized; it must equal the brute force above bit for bit.
TEST(AllPairsRelaxation, EqualsBruteForceBitwise) {
  std::mt19937_64 rng(1214);
  ThreadPool pool(2);
  int cases = 0;
  for (Metric metric : {Metric::Angles, Metric::Actuator})
    for (int with_steps = 0; with_steps < 2; ++with_steps)
      for (size_t ns : {size_t{0}, size_t{1}, size_t{7}, size_t{64}, size_t{333}, size_t{1500}})
        for (size_t nt : {size_t{0}, size_t{1}, size_t{15}, size_t{16}, size_t{17}, size_t{250}}) {
          auto [sources, cost, targets, control] =
              randomCase(rng, ns, nt, metric, with_steps, cases++ % 2 ? &pool : nullptr);
          RelaxationOutput library;
          relaxLayerAllPairs(sources, cost, targets, control, library);
          SCOPED_TRACE("case " + std::to_string(cases));
          expectBitwiseEqual(library, bruteForce(sources, cost, targets, metric, control.max_step));
        }
}

TEST(TiledRelaxation, EqualsAllPairsBitwiseOnAdversarialLayers) {
  std::mt19937_64 rng(2026);
  const size_t sizes[] = {0, 1, 2, 15, 16, 17, 31, 32, 33, 100, 517};
  ThreadPool pool(2);
  int cases = 0, ties_seen = 0;
  for (Metric metric : {Metric::Angles, Metric::Actuator})
    for (int with_steps = 0; with_steps < 2; ++with_steps)
      for (size_t ns : sizes)
        for (size_t nt : {size_t{0}, size_t{1}, size_t{16}, size_t{47}, size_t{300}}) {
          auto [sources, cost, targets, control] =
              randomCase(rng, ns, nt, metric, with_steps, cases % 2 ? &pool : nullptr);
          RelaxationOutput tiled, plain;
          ASSERT_TRUE(relaxLayerTiled(sources, cost, targets, control, tiled));
          relaxLayerAllPairs(sources, cost, targets, control, plain);
          SCOPED_TRACE("case " + std::to_string(cases));
          expectBitwiseEqual(tiled, plain);
          expectBitwiseEqual(tiled, bruteForce(sources, cost, targets, metric, control.max_step));
          // A second step from the first one's targets, reusing their tile order.
          LayerPoints next = randomLayer(rng, 40, metric, &targets);
          targets.order = tiled.target_order;
          RelaxationOutput tiled2, plain2;
          ASSERT_TRUE(relaxLayerTiled(targets, tiled.cost, next, control, tiled2));
          relaxLayerAllPairs(targets, plain.cost, next, control, plain2);
          expectBitwiseEqual(tiled2, plain2);
          for (size_t v = 0; v < nt; ++v)
            for (size_t u = 0; u < ns; ++u)
              if (plain.pred[v] >= 0 && static_cast<size_t>(plain.pred[v]) != u && cost[u] == cost[plain.pred[v]] &&
                  std::memcmp(&sources.features[u], &sources.features[plain.pred[v]], sizeof(Feature)) == 0)
                ++ties_seen;
          ++cases;
        }
  EXPECT_GT(ties_seen, 50) << "the layers should contain exact ties for the lowest-index rule";
}

TEST(TiledRelaxation, NoSourceOfFiniteCostReachesNothing) {
  std::mt19937_64 rng(7);
  LayerPoints sources = randomLayer(rng, 40, Metric::Angles, nullptr);
  std::vector<double> cost(40, std::numeric_limits<double>::infinity());
  LayerPoints targets = randomLayer(rng, 20, Metric::Angles, nullptr);
  RelaxationOutput out;
  ASSERT_TRUE(relaxLayerTiled(sources, cost, targets, RelaxationControl{}, out));
  for (size_t v = 0; v < 20; ++v) {
    EXPECT_EQ(out.cost[v], std::numeric_limits<double>::infinity());
    EXPECT_EQ(out.pred[v], -1);
  }
}
