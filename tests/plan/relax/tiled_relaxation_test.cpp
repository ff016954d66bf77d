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

#include "roadmap/relax/layered_relaxation.h"

using namespace roadmap;

namespace {

Feature randomFeature(std::mt19937_64& rng, Metric metric) {
  std::uniform_real_distribution<double> theta(-M_PI, M_PI), phi(0.0, 2.5), len(-0.05, 0.05);
  Feature f;
  for (int k = 0; k < 6; ++k) f.v[k] = metric == Metric::Actuator ? len(rng) : (k % 2 == 0 ? theta(rng) : phi(rng));
  if (metric == Metric::Angles && rng() % 8 == 0) f.v[0] = (rng() % 2 ? M_PI : -M_PI + 1e-12);  // the wrap's edges
  return f;
}

LayerPoints randomLayer(std::mt19937_64& rng, size_t n, Metric metric, const LayerPoints* copy_from) {
  LayerPoints p;
  for (size_t i = 0; i < n; ++i) {
    Feature f = randomFeature(rng, metric);
    if (copy_from && !copy_from->features.empty() && rng() % 4 == 0) {
      f = copy_from->features[rng() % copy_from->features.size()];  // a target on top of a source
      if (rng() % 2) f.v[rng() % 6] += (rng() % 2 ? 1e-9 : -1e-9);  // or a hair beside it
    }
    p.features.push_back(f);
    GridSteps g;
    for (auto& x : g) x = static_cast<int8_t>(rng() % 6);
    p.steps.push_back(g);
  }
  return p;
}

// Duplicates and near-duplicates among the sources, with equal or nearly equal costs.
std::vector<double> randomCosts(std::mt19937_64& rng, LayerPoints& sources) {
  std::uniform_real_distribution<double> c(0.0, 3.0);
  std::vector<double> cost(sources.features.size());
  for (size_t i = 0; i < cost.size(); ++i) {
    cost[i] = c(rng);
    if (i > 0 && rng() % 3 == 0) {
      const size_t j = rng() % i;
      sources.features[i] = sources.features[j];
      sources.steps[i] = sources.steps[j];
      cost[i] = cost[j];
      if (rng() % 2) cost[i] = std::nextafter(cost[j], rng() % 2 ? 10.0 : -1.0);
    }
    if (rng() % 11 == 0) cost[i] = std::numeric_limits<double>::infinity();
  }
  return cost;
}

void expectBitwiseEqual(const RelaxationOutput& a, const RelaxationOutput& b) {
  ASSERT_EQ(a.cost.size(), b.cost.size());
  EXPECT_EQ(0, std::memcmp(a.cost.data(), b.cost.data(), a.cost.size() * sizeof(double)));
  EXPECT_EQ(a.pred, b.pred);
}

// An independent brute force: every pair, one at a time, the weight written out as docs/spec.md 4.5
// defines it (difference, thetas wrapped into (-pi, pi], squares summed in coordinate order,
// sqrt), a strict comparison so that ties keep the lowest source index.
RelaxationOutput bruteForce(const LayerPoints& sources, const std::vector<double>& cost, const LayerPoints& targets,
                            Metric metric, std::optional<int> max_step) {
  RelaxationOutput out;
  out.cost.assign(targets.features.size(), std::numeric_limits<double>::infinity());
  out.pred.assign(targets.features.size(), -1);
  for (size_t v = 0; v < targets.features.size(); ++v)
    for (size_t u = 0; u < sources.features.size(); ++u) {
      if (!(cost[u] < std::numeric_limits<double>::infinity())) continue;
      bool near = true;
      for (int k = 0; k < 6 && max_step; ++k)
        near = near && std::abs(sources.steps[u][k] - targets.steps[v][k]) <= *max_step;
      if (!near) continue;
      double sum = 0;
      for (int k = 0; k < 6; ++k) {
        double d = sources.features[u].v[k] - targets.features[v].v[k];
        if (metric == Metric::Angles && k % 2 == 0) {
          if (d > M_PI)
            d -= 2 * M_PI;
          else if (d <= -M_PI)
            d += 2 * M_PI;
        }
        sum += d * d;
      }
      const double w = cost[u] + std::sqrt(sum);
      if (w < out.cost[v]) {
        out.cost[v] = w;
        out.pred[v] = static_cast<int32_t>(u);
      }
    }
  return out;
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
          LayerPoints sources = randomLayer(rng, ns, metric, nullptr);
          std::vector<double> cost = randomCosts(rng, sources);
          LayerPoints targets = randomLayer(rng, nt, metric, &sources);
          RelaxationControl control;
          control.metric = metric;
          if (with_steps) control.max_step = 1 + static_cast<int>(rng() % 3);
          control.pool = (cases++ % 2) ? &pool : nullptr;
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
          LayerPoints sources = randomLayer(rng, ns, metric, nullptr);
          std::vector<double> cost = randomCosts(rng, sources);
          LayerPoints targets = randomLayer(rng, nt, metric, &sources);
          RelaxationControl control;
          control.metric = metric;
          if (with_steps) control.max_step = 1 + static_cast<int>(rng() % 3);
          control.pool = (cases % 2) ? &pool : nullptr;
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
