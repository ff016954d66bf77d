// Synthetic layers for the relaxation tests, built to hit their edge cases (thetas on both sides of +-pi,
// targets on top of a source or a hair beside one, duplicate sources with equal or nearly equal costs,
// infinite costs), and the brute force the relaxations are held to.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "roadmap/relax/layered_relaxation.h"

namespace roadmap::testing {

// A product metric's features of `dims` coordinates (an arm of dims / 2 sections; the rest 0): angles (theta
// in (-pi, pi], phi in [0, 2.5), the first theta now and then on the wrap's edges) or actuator lengths in
// (-0.05, 0.05).
inline Feature randomFeature(std::mt19937_64& rng, Metric metric, int dims = kFeatureDims) {
  std::uniform_real_distribution<double> theta(-M_PI, M_PI), phi(0.0, 2.5), len(-0.05, 0.05);
  Feature f;
  for (int k = 0; k < dims; ++k) f.v[k] = metric == Metric::Actuator ? len(rng) : (k % 2 == 0 ? theta(rng) : phi(rng));
  if (metric == Metric::Angles && rng() % 8 == 0) f.v[0] = (rng() % 2 ? M_PI : -M_PI + 1e-12);
  return f;
}

// n points of feature(rng) with grid steps in [0, 6) in the first dims indices (the rest 0); one in four
// (with copy_from) on top of a point of copy_from, half of those a hair beside it in one of the first dims
// coordinates.
template <class MakeFeature>
LayerPoints randomLayer(std::mt19937_64& rng, size_t n, MakeFeature feature, const LayerPoints* copy_from,
                        int dims = kFeatureDims) {
  LayerPoints p;
  for (size_t i = 0; i < n; ++i) {
    Feature f = feature(rng);
    if (copy_from && !copy_from->features.empty() && rng() % 4 == 0) {
      f = copy_from->features[rng() % copy_from->features.size()];
      if (rng() % 2) f.v[rng() % dims] += (rng() % 2 ? 1e-9 : -1e-9);
    }
    p.features.push_back(f);
    GridSteps g{};
    for (int k = 0; k < dims; ++k) g[k] = static_cast<int8_t>(rng() % 6);
    p.steps.push_back(g);
  }
  return p;
}

inline LayerPoints randomLayer(std::mt19937_64& rng, size_t n, Metric metric, const LayerPoints* copy_from,
                               int dims = kFeatureDims) {
  return randomLayer(
      rng, n, [metric, dims](std::mt19937_64& r) { return randomFeature(r, metric, dims); }, copy_from, dims);
}

// Costs in [0, 3); a third of the sources made duplicates of an earlier one with an equal cost or one ulp
// beside it; one in eleven infinite.
inline std::vector<double> randomCosts(std::mt19937_64& rng, LayerPoints& sources) {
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

inline void expectBitwiseEqual(const RelaxationOutput& a, const RelaxationOutput& b) {
  ASSERT_EQ(a.cost.size(), b.cost.size());
  // memcmp of two empty arrays would be given null pointers.
  if (!a.cost.empty()) {
    EXPECT_EQ(0, std::memcmp(a.cost.data(), b.cost.data(), a.cost.size() * sizeof(double)));
  }
  EXPECT_EQ(a.pred, b.pred);
}

// An angle difference wrapped into (-pi, pi].
inline double wrapAngle(double d) {
  if (d > M_PI) return d - 2 * M_PI;
  if (d <= -M_PI) return d + 2 * M_PI;
  return d;
}

// Every pair, one at a time: cost + sqrt(squared(source, target)), the squares summed in coordinate order by
// the caller; sources of infinite cost and pairs more than max_step grid steps apart (in any grid index: those
// past the arm's are 0 on both sides) skipped; a strict comparison keeps the lowest source index on ties.
template <class SquaredWeight>
RelaxationOutput bruteForceRelaxation(const LayerPoints& sources, const std::vector<double>& cost,
                                      const LayerPoints& targets, std::optional<int> max_step, SquaredWeight squared) {
  RelaxationOutput out;
  out.reset(targets.features.size());
  for (size_t v = 0; v < targets.features.size(); ++v)
    for (size_t u = 0; u < sources.features.size(); ++u) {
      if (!(cost[u] < std::numeric_limits<double>::infinity())) continue;
      bool near = true;
      for (int k = 0; k < kMaxFeatureDims && max_step; ++k)
        near = near && std::abs(sources.steps[u][k] - targets.steps[v][k]) <= *max_step;
      if (!near) continue;
      const double w = cost[u] + std::sqrt(squared(sources.features[u], targets.features[v]));
      if (w < out.cost[v]) {
        out.cost[v] = w;
        out.pred[v] = static_cast<int32_t>(u);
      }
    }
  return out;
}

}  // namespace roadmap::testing
