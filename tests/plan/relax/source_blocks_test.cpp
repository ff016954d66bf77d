// The pruned best-source search of one target (used by the layered search after a rejected
// motion) against a plain loop written here: every source, cost + the weight over the points' coordinates, ties
// to the lowest index, excluded sources skipped, and after costs rise. Layers of a few thousand points in k-d order
// and in index order, duplicate sources (exact ties), infinite costs, thetas at +-pi, both metrics, every feature
// dimension.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "random_layers.h"
#include "roadmap/relax/layered_relaxation.h"
#include "roadmap/relax/source_blocks.h"

using namespace roadmap;
using roadmap::testing::randomFeature;

namespace {

// The weight over the first dims coordinates, written out: differences (thetas wrapped into (-pi, pi] for
// angles), squares summed in coordinate order, sqrt.
double weight(const Feature& a, const Feature& b, Metric metric, int dims) {
  double sum = 0;
  for (int k = 0; k < dims; ++k) {
    const double d = a.v[k] - b.v[k];
    const double x = metric == Metric::Angles && k % 2 == 0 ? roadmap::testing::wrapAngle(d) : d;
    sum += x * x;
  }
  return std::sqrt(sum);
}

void bruteForce(const LayerPoints& src, const std::vector<double>& cost, const Feature& t,
                const std::vector<int32_t>& excluded, Metric metric, int dims, double& best, int32_t& pred) {
  best = INFINITY;
  pred = -1;
  for (size_t u = 0; u < src.features.size(); ++u) {
    if (std::find(excluded.begin(), excluded.end(), static_cast<int32_t>(u)) != excluded.end()) continue;
    const double w = cost[u] + weight(src.features[u], t, metric, dims);
    if (w < best) best = w, pred = static_cast<int32_t>(u);
  }
}

// Returns the exact ties met (a duplicate of the best source). With expect_ties there must be some (where
// costs dominate the weights, as actuator lengths in few dimensions, the same few cheap sources win every query).
int checkLayer(uint64_t seed, size_t n, Metric metric, bool kd_order, int dims = 6, bool expect_ties = true) {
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
    src.features.push_back(randomFeature(rng, metric, dims));
    cost.push_back(rng() % 16 == 0 ? INFINITY : c(rng));
  }
  if (kd_order) {  // the order the layered search hands over: the tiled relaxation's target order
    RelaxationControl control;
    control.metric = metric;
    control.feature_dims = dims;
    RelaxationOutput out;
    LayerPoints prev;
    prev.features.push_back(randomFeature(rng, metric, dims));
    relaxLayerTiled(prev, {0.0}, src, control, out);
    src.order = out.target_order;
    EXPECT_EQ(src.order.size(), n);
  }
  SourceBlocks blocks(src, cost, metric, dims);
  int ties = 0, with_exclusions = 0;
  for (int q = 0; q < 300; ++q) {
    Feature t = q % 3 == 0 ? src.features[rng() % n] : randomFeature(rng, metric, dims);
    std::vector<int32_t> excluded;
    double best, want;
    int32_t pred, want_pred;
    bruteForce(src, cost, t, excluded, metric, dims, want, want_pred);
    for (int round = 0; round < 4 && want_pred >= 0; ++round) {
      blocks.best(t, excluded, best, pred);
      EXPECT_EQ(pred, want_pred) << "seed " << seed << " query " << q << " round " << round;
      EXPECT_EQ(best, want);
      if (pred != want_pred) return ties;
      for (size_t u = 0; u < n; ++u)
        ties += u != static_cast<size_t>(want_pred) && cost[u] + weight(src.features[u], t, metric, dims) == want;
      excluded.push_back(want_pred);  // the next round: the best motion was rejected
      std::sort(excluded.begin(), excluded.end());
      with_exclusions += round > 0;
      bruteForce(src, cost, t, excluded, metric, dims, want, want_pred);
    }
  }
  if (expect_ties) {
    EXPECT_GT(ties, 0) << "the layers must hold exact ties";
  }
  EXPECT_GT(with_exclusions, 100);
  // Costs rise (some sources become unreachable); the blocks follow.
  std::uniform_real_distribution<double> rise(0.0, 1.0);
  for (int q = 0; q < 100; ++q) {
    for (int r = 0; r < 50; ++r) {
      const uint32_t u = static_cast<uint32_t>(rng() % n);
      cost[u] = rng() % 5 == 0 ? INFINITY : cost[u] + rise(rng);
      blocks.update(u, cost[u]);
    }
    const Feature t = randomFeature(rng, metric, dims);
    double best, want;
    int32_t pred, want_pred;
    bruteForce(src, cost, t, {}, metric, dims, want, want_pred);
    blocks.best(t, {}, best, pred);
    EXPECT_EQ(pred, want_pred) << "after rises, seed " << seed << " query " << q;
    EXPECT_EQ(best, want);
    if (pred != want_pred) return ties;
  }
  // The ordered walk of one target gives every reachable source in increasing total, ties to the lowest index.
  const Feature t = randomFeature(rng, metric, dims);
  std::vector<std::pair<double, int32_t>> want;
  for (size_t u = 0; u < n; ++u)
    if (cost[u] < INFINITY)
      want.emplace_back(cost[u] + weight(src.features[u], t, metric, dims), static_cast<int32_t>(u));
  std::sort(want.begin(), want.end());
  SourceBlocks::Ordered walk(blocks, t);
  for (const auto& [total, u] : want) {
    double got_total = 0;
    int32_t got = -1;
    EXPECT_TRUE(walk.next(got_total, got));
    EXPECT_EQ(got, u);
    EXPECT_EQ(got_total, total);
    if (got != u) return ties;
  }
  double total;
  int32_t u;
  EXPECT_FALSE(walk.next(total, u));
  return ties;
}

}  // namespace

TEST(SourceBlocks, BestSourceEqualsBruteForceOnBothMetricsAndOrders) {
  for (Metric metric : kMetrics)
    for (bool kd : {false, true}) {
      checkLayer(1 + kd, 3000, metric, kd);
      checkLayer(7 + kd, 65, metric, kd);  // one block and a bit
    }
}

TEST(SourceBlocks, BestSourceEqualsBruteForceInEveryDimension) {
  for (int dims : {2, 4, 8, 10}) {
    SCOPED_TRACE("dims " + std::to_string(dims));
    int ties = 0;
    for (Metric metric : kMetrics) {
      ties += checkLayer(20 + dims, 1000, metric, true, dims, false);
      ties += checkLayer(30 + dims, 65, metric, false, dims, false);
    }
    EXPECT_GT(ties, 0) << "the layers must hold exact ties";
  }
}

TEST(SourceBlocks, RefusesADimensionOtherThanTwoPerSection) {
  for (int dims : {0, 3, 7, 12})
    EXPECT_THROW(SourceBlocks(LayerPoints{}, {}, Metric::Angles, dims), std::invalid_argument);
}

TEST(SourceBlocks, EmptyAndUnreachableLayersHaveNoBest) {
  LayerPoints src;
  std::mt19937_64 rng(3);
  for (int i = 0; i < 100; ++i) src.features.push_back(randomFeature(rng, Metric::Angles));
  double best;
  int32_t pred;
  SourceBlocks none(src, std::vector<double>(100, INFINITY), Metric::Angles, kFeatureDims);
  none.best(src.features[0], {}, best, pred);
  EXPECT_EQ(pred, -1);
  EXPECT_TRUE(std::isinf(best));
  SourceBlocks empty(LayerPoints{}, {}, Metric::Angles, kFeatureDims);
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
          for (int k = 0; k < kFeatureDims; ++k) f.v[k] += jitter(rng);  // the arm's coordinates only
          src.features.push_back(f);
          cost.push_back(base + noise(rng));
        }
      }
      SourceBlocks blocks(src, cost, metric, kFeatureDims);
      double best, want;
      int32_t pred, want_pred;
      bruteForce(src, cost, t, {}, metric, kFeatureDims, want, want_pred);
      blocks.best(t, {}, best, pred);
      ASSERT_EQ(pred, want_pred) << "layer " << layer;
      ASSERT_EQ(best, want);
    }
  }
}
