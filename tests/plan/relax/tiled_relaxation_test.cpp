// The tiled relaxation against the plain all-pairs loop on synthetic layers built to hit
// its edge cases: exact ties (duplicate sources and costs), near ties below float
// resolution (the float screen must hand them to the double recheck), thetas on both sides
// of +-pi, infinite costs and costs beyond float range, empty layers, both metrics, with and without max_step, and
// layer sizes around the tile (16) and block (32) sizes; points of every feature dimension (1 to 5 sections).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

#include "random_layers.h"
#include "roadmap/relax/layered_relaxation.h"

using namespace roadmap;
using roadmap::testing::expectBitwiseEqual;
using roadmap::testing::randomCosts;
using roadmap::testing::randomLayer;

namespace {

constexpr int kEveryDims[] = {2, 4, 6, 8, 10};

// An independent brute force: every pair, one at a time, the weight written out as docs/spec.md 4.5
// defines it over the dims coordinates (difference, thetas wrapped into (-pi, pi], squares summed in
// coordinate order, sqrt), a strict comparison so that ties keep the lowest source index.
RelaxationOutput bruteForce(const LayerPoints& sources, const std::vector<double>& cost, const LayerPoints& targets,
                            Metric metric, std::optional<int> max_step, int dims = 6) {
  return roadmap::testing::bruteForceRelaxation(
      sources, cost, targets, max_step, [metric, dims](const Feature& a, const Feature& b) {
        double sum = 0;
        for (int k = 0; k < dims; ++k) {
          const double d = a.v[k] - b.v[k];
          const double x = metric == Metric::Angles && k % 2 == 0 ? roadmap::testing::wrapAngle(d) : d;
          sum += x * x;
        }
        return sum;
      });
}

// One relaxation step of points of dims coordinates: sources with their costs, targets partly on top of them,
// a control on one thread or on the pool; with_steps, a max_step of 1 to 3.
struct Case {
  LayerPoints sources;
  std::vector<double> cost;
  LayerPoints targets;
  RelaxationControl control;
};
Case randomCase(std::mt19937_64& rng, size_t ns, size_t nt, Metric metric, bool with_steps, ThreadPool* pool,
                int dims = 6) {
  Case c;
  c.sources = randomLayer(rng, ns, metric, nullptr, dims);
  c.cost = randomCosts(rng, c.sources);
  c.targets = randomLayer(rng, nt, metric, &c.sources, dims);
  c.control.metric = metric;
  c.control.feature_dims = dims;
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

// Every dimension, both metrics, with and without max_step: the tiled relaxation and the all-pairs one equal
// the brute force over that many coordinates, also on a second step that reuses the first one's tile order.
TEST(TiledRelaxation, EqualsBruteForceBitwiseInEveryDimension) {
  std::mt19937_64 rng(5150);
  ThreadPool pool(2);
  int cases = 0;
  for (int dims : kEveryDims) {
    int ties = 0, unreached = 0;
    for (Metric metric : kMetrics)
      for (int with_steps = 0; with_steps < 2; ++with_steps)
        for (size_t ns : {size_t{1}, size_t{33}, size_t{517}, size_t{2000}})
          for (size_t nt : {size_t{1}, size_t{17}, size_t{300}}) {
            SCOPED_TRACE("dims " + std::to_string(dims) + " case " + std::to_string(cases));
            auto [sources, cost, targets, control] =
                randomCase(rng, ns, nt, metric, with_steps, cases++ % 2 ? &pool : nullptr, dims);
            const RelaxationOutput expected = bruteForce(sources, cost, targets, metric, control.max_step, dims);
            RelaxationOutput tiled, plain;
            ASSERT_TRUE(relaxLayerTiled(sources, cost, targets, control, tiled));
            relaxLayerAllPairs(sources, cost, targets, control, plain);
            expectBitwiseEqual(tiled, expected);
            expectBitwiseEqual(plain, expected);
            LayerPoints next = randomLayer(rng, 60, metric, &targets, dims);
            targets.order = tiled.target_order;
            RelaxationOutput tiled2;
            ASSERT_TRUE(relaxLayerTiled(targets, tiled.cost, next, control, tiled2));
            expectBitwiseEqual(tiled2, bruteForce(targets, expected.cost, next, metric, control.max_step, dims));
            for (size_t v = 0; v < nt; ++v) {
              unreached += expected.pred[v] < 0;
              if (expected.pred[v] < 0) continue;
              const size_t p = static_cast<size_t>(expected.pred[v]);
              for (size_t u = p + 1; u < ns; ++u)  // a later duplicate of the winner lost the tie
                ties +=
                    cost[u] == cost[p] && std::memcmp(&sources.features[u], &sources.features[p], sizeof(Feature)) == 0;
            }
          }
    EXPECT_GT(ties, 10) << "dims " << dims << ": the layers should hold exact ties";
    EXPECT_GT(unreached, 0) << "dims " << dims << ": max_step should leave targets unreached";
  }
}

// Beyond six coordinates the last ones count: the brute force over six gives other costs than over all.
TEST(TiledRelaxation, UsesEveryCoordinateOfItsDimension) {
  std::mt19937_64 rng(88);
  for (int dims : {8, 10})
    for (Metric metric : kMetrics) {
      auto [sources, cost, targets, control] = randomCase(rng, 300, 100, metric, false, nullptr, dims);
      RelaxationOutput tiled;
      ASSERT_TRUE(relaxLayerTiled(sources, cost, targets, control, tiled));
      expectBitwiseEqual(tiled, bruteForce(sources, cost, targets, metric, std::nullopt, dims));
      const RelaxationOutput six = bruteForce(sources, cost, targets, metric, std::nullopt, 6);
      EXPECT_NE(0, std::memcmp(six.cost.data(), tiled.cost.data(), six.cost.size() * sizeof(double)));
    }
}

TEST(TiledRelaxation, StopsAtAPassedDeadlineInEveryDimension) {
  std::mt19937_64 rng(404);
  for (int dims : kEveryDims) {
    SCOPED_TRACE("dims " + std::to_string(dims));
    auto [sources, cost, targets, control] = randomCase(rng, 400, 200, Metric::Angles, true, nullptr, dims);
    RelaxationOutput out;
    control.deadline = Deadline(Deadline::Clock::now() - std::chrono::seconds(1));
    EXPECT_FALSE(relaxLayerTiled(sources, cost, targets, control, out));
    CancelFlag flag = std::make_shared<std::atomic<bool>>(true);
    control.deadline = Deadline().cancelledBy(flag);
    EXPECT_FALSE(relaxLayerTiled(sources, cost, targets, control, out));
    control.deadline = Deadline::afterMs(600000);  // far away: the step completes
    ASSERT_TRUE(relaxLayerTiled(sources, cost, targets, control, out));
    expectBitwiseEqual(out, bruteForce(sources, cost, targets, Metric::Angles, control.max_step, dims));
  }
}

TEST(LayeredRelaxation, RefusesADimensionOtherThanTwoPerSection) {
  std::mt19937_64 rng(9);
  auto [sources, cost, targets, control] = randomCase(rng, 50, 20, Metric::Angles, false, nullptr, 6);
  for (int dims : {-2, 0, 1, 3, 5, 7, 9, 11, 12}) {
    SCOPED_TRACE("dims " + std::to_string(dims));
    control.feature_dims = dims;
    RelaxationOutput out;
    try {
      relaxLayerTiled(sources, cost, targets, control, out);
      ADD_FAILURE() << "the tiled relaxation took it";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("feature_dims " + std::to_string(dims)), std::string::npos) << e.what();
    }
    EXPECT_THROW(relaxLayerAllPairs(sources, cost, targets, control, out), std::invalid_argument);
    EXPECT_THROW(relaxLayerTiled(LayerPoints{}, {}, LayerPoints{}, control, out), std::invalid_argument);
  }
}

// Every block of a layer may stay open for a tile (one point, one cost: every bound equals the best): more
// than 4096 of them.
TEST(TiledRelaxation, KeepsEveryBlockOfALargeLayerOpen) {
  std::mt19937_64 rng(31);
  const size_t ns = 4200 * 32;
  LayerPoints sources;
  sources.features.assign(ns, roadmap::testing::randomFeature(rng, Metric::Angles));
  sources.steps.assign(ns, GridSteps{});
  const std::vector<double> cost(ns, 1.0);
  LayerPoints targets = randomLayer(rng, 20, Metric::Angles, nullptr);
  RelaxationOutput out;
  ASSERT_TRUE(relaxLayerTiled(sources, cost, targets, RelaxationControl{}, out));
  expectBitwiseEqual(out, bruteForce(sources, cost, targets, Metric::Angles, std::nullopt));
  EXPECT_EQ(out.evaluations, ns * 20);  // no block could be skipped
}
