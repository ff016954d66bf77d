// A third metric, defined only here (metric_extension.h), through the relaxation's templates:
// the tiled and the all-pairs relaxation instantiated for it must equal a brute force written
// with its own weight, sqrt(sum_i (3 phi_i - 3 phi'_i)^2 + wrap(theta_i - theta'_i)^2), bit for
// bit, ties to the lowest source index; and differ from what the two product metrics' kernels
// give on the same features (so its own kernels ran).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <random>

#include "metric_extension.h"
#include "tiled_relaxation_impl.h"

using namespace roadmap;
using test_metrics::WeightedBendMetric;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Features as the metric makes them, from theta in (-pi, pi] and phi in [0, 2.5); a theta
// on the wrap's edges now and then.
Feature randomFeature(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> theta(-M_PI, M_PI), phi(0.0, 2.5);
  Feature f;
  for (int i = 0; i < kSections; ++i) {
    ArcParams arc;
    arc.theta = theta(rng);
    arc.phi = phi(rng);
    if (rng() % 8 == 0) arc.theta = rng() % 2 ? M_PI : -M_PI + 1e-12;
    WeightedBendMetric::sectionFeature(0.0, 0.0, arc, &f.v[2 * i]);
  }
  return f;
}

LayerPoints randomLayer(std::mt19937_64& rng, size_t n, const LayerPoints* copy_from) {
  LayerPoints p;
  for (size_t i = 0; i < n; ++i) {
    Feature f = randomFeature(rng);
    if (copy_from && !copy_from->features.empty() && rng() % 4 == 0)
      f = copy_from->features[rng() % copy_from->features.size()];  // a target on top of a source
    p.features.push_back(f);
    GridSteps g;
    for (auto& x : g) x = static_cast<int8_t>(rng() % 6);
    p.steps.push_back(g);
  }
  return p;
}

// Exact ties (duplicate sources with equal costs), costs one ulp apart, infinite costs.
std::vector<double> randomCosts(std::mt19937_64& rng, LayerPoints& sources) {
  std::uniform_real_distribution<double> c(0.0, 3.0);
  std::vector<double> cost(sources.features.size());
  for (size_t i = 0; i < cost.size(); ++i) {
    cost[i] = c(rng);
    if (i > 0 && rng() % 3 == 0) {
      const size_t j = rng() % i;
      sources.features[i] = sources.features[j];
      sources.steps[i] = sources.steps[j];
      cost[i] = rng() % 2 ? cost[j] : std::nextafter(cost[j], 10.0);
    }
    if (rng() % 11 == 0) cost[i] = kInf;
  }
  return cost;
}

// Every pair, one at a time: the weight of the metric (3 phi plain, theta wrapped into
// (-pi, pi]) summed in coordinate order, sqrt, plus the cost; a strict comparison keeps the
// lowest source index on ties.
RelaxationOutput bruteForce(const LayerPoints& sources, const std::vector<double>& cost, const LayerPoints& targets,
                            std::optional<int> max_step) {
  RelaxationOutput out;
  out.cost.assign(targets.features.size(), kInf);
  out.pred.assign(targets.features.size(), -1);
  for (size_t v = 0; v < targets.features.size(); ++v)
    for (size_t u = 0; u < sources.features.size(); ++u) {
      if (!(cost[u] < kInf)) continue;
      bool near = true;
      for (int k = 0; k < 6 && max_step; ++k)
        near = near && std::abs(sources.steps[u][k] - targets.steps[v][k]) <= *max_step;
      if (!near) continue;
      double sum = 0;
      for (int i = 0; i < kSections; ++i) {
        const double bend = sources.features[u].v[2 * i] - targets.features[v].v[2 * i];
        double turn = sources.features[u].v[2 * i + 1] - targets.features[v].v[2 * i + 1];
        if (turn > M_PI)
          turn -= 2 * M_PI;
        else if (turn <= -M_PI)
          turn += 2 * M_PI;
        sum += bend * bend;
        sum += turn * turn;
      }
      const double w = cost[u] + std::sqrt(sum);
      if (w < out.cost[v]) {
        out.cost[v] = w;
        out.pred[v] = static_cast<int32_t>(u);
      }
    }
  return out;
}

void expectBitwiseEqual(const RelaxationOutput& a, const RelaxationOutput& b) {
  ASSERT_EQ(a.cost.size(), b.cost.size());
  EXPECT_EQ(0, std::memcmp(a.cost.data(), b.cost.data(), a.cost.size() * sizeof(double)));
  EXPECT_EQ(a.pred, b.pred);
}

}  // namespace

TEST(MetricExtension, OwnKernelsEqualBruteForceAndDifferFromTheProductMetrics) {
  std::mt19937_64 rng(4604);
  ThreadPool pool(2);
  int cases = 0, ties = 0, unreached = 0;
  struct Size {
    size_t ns, nt;
  };
  for (int with_steps = 0; with_steps < 2; ++with_steps)
    for (Size size : {Size{1, 1}, Size{33, 17}, Size{517, 300}, Size{3000, 2000}}) {
      SCOPED_TRACE("case " + std::to_string(cases));
      LayerPoints sources = randomLayer(rng, size.ns, nullptr);
      std::vector<double> cost = randomCosts(rng, sources);
      LayerPoints targets = randomLayer(rng, size.nt, &sources);
      RelaxationControl control;
      if (with_steps) control.max_step = 2;
      control.pool = (cases++ % 2) ? &pool : nullptr;
      const RelaxationOutput expected = bruteForce(sources, cost, targets, control.max_step);
      RelaxationOutput tiled, all_pairs;
      ASSERT_TRUE(layered::relaxLayerTiledFor<WeightedBendMetric>(sources, cost, targets, control, tiled));
      ASSERT_TRUE(layered::relaxLayerAllPairsFor<WeightedBendMetric>(sources, cost, targets, control, all_pairs));
      expectBitwiseEqual(tiled, expected);
      expectBitwiseEqual(all_pairs, expected);
      for (size_t v = 0; v < targets.features.size(); ++v) {
        if (expected.pred[v] < 0) {
          ++unreached;
          continue;
        }
        const size_t p = static_cast<size_t>(expected.pred[v]);
        for (size_t u = p + 1; u < sources.features.size(); ++u)  // a later duplicate lost the tie
          if (cost[u] == cost[p] && sources.steps[u] == sources.steps[p] &&
              std::memcmp(&sources.features[u], &sources.features[p], sizeof(Feature)) == 0)
            ++ties;
      }
      if (size.ns < 500) continue;
      // The product metrics' kernels on the same features give other answers.
      for (Metric other : kMetrics) {
        control.metric = other;
        RelaxationOutput theirs;
        relaxLayerTiled(sources, cost, targets, control, theirs);
        EXPECT_NE(0, std::memcmp(theirs.cost.data(), expected.cost.data(), expected.cost.size() * sizeof(double)))
            << metricName(other);
      }
    }
  EXPECT_GT(ties, 0);       // duplicate sources did meet
  EXPECT_GT(unreached, 0);  // max_step left targets unreached
}
