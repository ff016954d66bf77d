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
#include "random_layers.h"
#include "tiled_relaxation_impl.h"

using namespace roadmap;
using roadmap::testing::expectBitwiseEqual;
using roadmap::testing::randomCosts;
using test_metrics::WeightedBendMetric;

namespace {

// Features as the metric makes them, from theta in (-pi, pi] and phi in [0, 2.5); a theta
// on the wrap's edges now and then.
Feature randomFeature(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> theta(-M_PI, M_PI), phi(0.0, 2.5);
  Feature f;
  for (int i = 0; i < kFeatureDims / 2; ++i) {
    ArcParams arc;
    arc.theta = theta(rng);
    arc.phi = phi(rng);
    if (rng() % 8 == 0) arc.theta = rng() % 2 ? M_PI : -M_PI + 1e-12;
    WeightedBendMetric::sectionFeature(0.0, 0.0, arc, &f.v[2 * i]);
  }
  return f;
}

// Every pair, one at a time: the weight of the metric (3 phi plain, theta wrapped into
// (-pi, pi]) summed in coordinate order, sqrt, plus the cost; a strict comparison keeps the
// lowest source index on ties.
RelaxationOutput bruteForce(const LayerPoints& sources, const std::vector<double>& cost, const LayerPoints& targets,
                            std::optional<int> max_step) {
  return roadmap::testing::bruteForceRelaxation(
      sources, cost, targets, max_step, [](const Feature& a, const Feature& b) {
        double sum = 0;
        for (int i = 0; i < kFeatureDims / 2; ++i) {
          const double bend = a.v[2 * i] - b.v[2 * i];
          const double turn = roadmap::testing::wrapAngle(a.v[2 * i + 1] - b.v[2 * i + 1]);
          sum += bend * bend;
          sum += turn * turn;
        }
        return sum;
      });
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
      LayerPoints sources = roadmap::testing::randomLayer(rng, size.ns, randomFeature, nullptr);
      std::vector<double> cost = randomCosts(rng, sources);
      LayerPoints targets = roadmap::testing::randomLayer(rng, size.nt, randomFeature, &sources);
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
