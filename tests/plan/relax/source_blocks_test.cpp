// The pruned best-source search of one target (used by the layered search after a rejected
// motion) against a plain loop written here: every source, cost + edgeWeight, ties to the lowest
// index, excluded sources skipped, and after costs rise. Layers of a few thousand points in k-d order and in index
// order, duplicate sources (exact ties), infinite costs, thetas at +-pi, both metrics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "random_layers.h"
#include "roadmap/relax/layered_relaxation.h"
#include "roadmap/relax/source_blocks.h"

using namespace roadmap;
using roadmap::testing::randomFeature;

namespace {

void bruteForce(const LayerPoints& src, const std::vector<double>& cost, const Feature& t,
                const std::vector<int32_t>& excluded, Metric metric, double& best, int32_t& pred) {
  best = INFINITY;
  pred = -1;
  for (size_t u = 0; u < src.features.size(); ++u) {
    if (std::find(excluded.begin(), excluded.end(), static_cast<int32_t>(u)) != excluded.end()) continue;
    const double w = cost[u] + edgeWeight(src.features[u], t, metric);
    if (w < best) best = w, pred = static_cast<int32_t>(u);
  }
}

void checkLayer(uint64_t seed, size_t n, Metric metric, bool kd_order) {
  std::mt19937_64 rng(seed);
  LayerPoints src;
  std::vector<double> cost;
  std::uniform_real_distribution<double> c(0.0, 3.0);
  for (size_t i = 0; i < n; ++i) {
    if (i > 0 && rng() % 10 == 0) {  // a duplicate of an earlier source, same cost: an exact tie
      const size_t j = rng() % i;
      src.features.push_back(src.features[j]);
      cost.push_back(cost[j]);
      continue;
    }
    src.features.push_back(randomFeature(rng, metric));
    cost.push_back(rng() % 16 == 0 ? INFINITY : c(rng));
  }
  if (kd_order) {  // the order the layered search hands over: the tiled relaxation's target order
    RelaxationControl control;
    control.metric = metric;
    RelaxationOutput out;
    LayerPoints prev;
    prev.features.push_back(randomFeature(rng, metric));
    relaxLayerTiled(prev, {0.0}, src, control, out);
    src.order = out.target_order;
    ASSERT_EQ(src.order.size(), n);
  }
  SourceBlocks blocks(src, cost, metric);
  int ties = 0, with_exclusions = 0;
  for (int q = 0; q < 300; ++q) {
    Feature t = q % 3 == 0 ? src.features[rng() % n] : randomFeature(rng, metric);
    std::vector<int32_t> excluded;
    double best, want;
    int32_t pred, want_pred;
    bruteForce(src, cost, t, excluded, metric, want, want_pred);
    for (int round = 0; round < 4 && want_pred >= 0; ++round) {
      blocks.best(t, excluded, best, pred);
      ASSERT_EQ(pred, want_pred) << "seed " << seed << " query " << q << " round " << round;
      ASSERT_EQ(best, want);
      for (size_t u = 0; u < n; ++u)
        ties += u != static_cast<size_t>(want_pred) && cost[u] + edgeWeight(src.features[u], t, metric) == want;
      excluded.push_back(want_pred);  // the next round: the best motion was rejected
      std::sort(excluded.begin(), excluded.end());
      with_exclusions += round > 0;
      bruteForce(src, cost, t, excluded, metric, want, want_pred);
    }
  }
  EXPECT_GT(ties, 0) << "the layers must hold exact ties";
  EXPECT_GT(with_exclusions, 100);
  // Costs rise (some sources become unreachable); the blocks follow.
  std::uniform_real_distribution<double> rise(0.0, 1.0);
  for (int q = 0; q < 100; ++q) {
    for (int r = 0; r < 50; ++r) {
      const uint32_t u = static_cast<uint32_t>(rng() % n);
      cost[u] = rng() % 5 == 0 ? INFINITY : cost[u] + rise(rng);
      blocks.update(u, cost[u]);
    }
    const Feature t = randomFeature(rng, metric);
    double best, want;
    int32_t pred, want_pred;
    bruteForce(src, cost, t, {}, metric, want, want_pred);
    blocks.best(t, {}, best, pred);
    ASSERT_EQ(pred, want_pred) << "after rises, seed " << seed << " query " << q;
    ASSERT_EQ(best, want);
  }
}

}  // namespace

TEST(SourceBlocks, BestSourceEqualsBruteForceOnBothMetricsAndOrders) {
  for (Metric metric : kMetrics)
    for (bool kd : {false, true}) {
      checkLayer(1 + kd, 3000, metric, kd);
      checkLayer(7 + kd, 65, metric, kd);  // one block and a bit
    }
}

TEST(SourceBlocks, EmptyAndUnreachableLayersHaveNoBest) {
  LayerPoints src;
  std::mt19937_64 rng(3);
  for (int i = 0; i < 100; ++i) src.features.push_back(randomFeature(rng, Metric::Angles));
  double best;
  int32_t pred;
  SourceBlocks none(src, std::vector<double>(100, INFINITY), Metric::Angles);
  none.best(src.features[0], {}, best, pred);
  EXPECT_EQ(pred, -1);
  EXPECT_TRUE(std::isinf(best));
  SourceBlocks empty(LayerPoints{}, {}, Metric::Angles);
  empty.best(src.features[0], {}, best, pred);
  EXPECT_EQ(pred, -1);
}

// Tight blocks whose best weights all lie within 1e-4 of each other: only a bound that is exact
// up to rounding keeps the right block (a looser cut-off skips the winner).
TEST(SourceBlocks, NearTiesAcrossTightBlocks) {
  for (Metric metric : kMetrics) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> jitter(-1e-6, 1e-6), noise(0.0, 1e-4);
    for (int layer = 0; layer < 20; ++layer) {
      const Feature t = randomFeature(rng, metric);
      LayerPoints src;
      std::vector<double> cost;
      for (int cluster = 0; cluster < 40; ++cluster) {
        const Feature center = randomFeature(rng, metric);
        const double base = 4.0 - edgeWeight(center, t, metric);
        for (uint32_t i = 0; i < SourceBlocks::kSize; ++i) {
          Feature f = center;
          for (double& x : f.v) x += jitter(rng);
          src.features.push_back(f);
          cost.push_back(base + noise(rng));
        }
      }
      SourceBlocks blocks(src, cost, metric);
      double best, want;
      int32_t pred, want_pred;
      bruteForce(src, cost, t, {}, metric, want, want_pred);
      blocks.best(t, {}, best, pred);
      ASSERT_EQ(pred, want_pred) << "layer " << layer;
      ASSERT_EQ(best, want);
    }
  }
}
