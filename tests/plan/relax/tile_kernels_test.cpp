// The tile kernels of every instruction set this CPU runs (AVX-512, AVX2) against the baseline ones, bit for
// bit, for every feature dimension, both metrics, with and without max_step: box bounds, the block screen, the
// relaxation over runs of sources (with its float screen) and the all-pairs kernel, on the same tiles. The
// baseline's results are held to a brute force written here, so that the reference is not only the code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "random_layers.h"
#include "tiled_relaxation_impl.h"

using namespace roadmap;
using roadmap::testing::randomCosts;
using roadmap::testing::randomLayer;

namespace {

struct Isa {
  const char* name;
  const tile::DimKernels* kernels;
};

// The instruction sets besides the baseline that this CPU runs, with M's kernels of dimension dims.
template <class M>
std::vector<Isa> fasterIsas(int dims) {
  std::vector<Isa> isas;
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl"))
    isas.push_back({"avx512", &tile::avx512::kernels<M>().forDims(dims)});
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    isas.push_back({"avx2", &tile::avx2::kernels<M>().forDims(dims)});
  return isas;
}

// The smallest cost(u) + w(u, t) over the sources u of finite cost (within max_step when >= 0), the weight
// over dims coordinates written out (thetas wrapped for angles); ties to the lowest index.
void bruteForce(const LayerPoints& sources, const std::vector<double>& cost, const Feature& t, const GridSteps& ts,
                Metric metric, int dims, int max_step, double& best, int64_t& pred) {
  best = std::numeric_limits<double>::infinity();
  pred = -1;
  for (size_t u = 0; u < cost.size(); ++u) {
    if (!(cost[u] < std::numeric_limits<double>::infinity())) continue;
    bool near = true;
    for (int k = 0; k < dims && max_step >= 0; ++k) near = near && std::abs(sources.steps[u][k] - ts[k]) <= max_step;
    if (!near) continue;
    double sum = 0;
    for (int k = 0; k < dims; ++k) {
      const double d = sources.features[u].v[k] - t.v[k];
      const double x = metric == Metric::Angles && k % 2 == 0 ? roadmap::testing::wrapAngle(d) : d;
      sum += x * x;
    }
    const double w = cost[u] + std::sqrt(sum);
    if (w < best) best = w, pred = static_cast<int64_t>(u);
  }
}

void expectSameLanes(const tile::TileTargets& a, const tile::TileTargets& b, const std::string& what) {
  EXPECT_EQ(0, std::memcmp(a.best, b.best, sizeof a.best)) << what;
  EXPECT_EQ(0, std::memcmp(a.pred, b.pred, sizeof a.pred)) << what;
}

struct Seen {
  int improvable = 0, not_improvable = 0, reached = 0, steps_mattered = 0;
};

template <class M, int D>
void checkKernels(std::mt19937_64& rng, bool with_steps, Seen& seen) {
  const Metric metric = M::kId;
  const int max_step = with_steps ? 2 : -1;
  LayerPoints sources = randomLayer(rng, 700, metric, nullptr, D);
  const std::vector<double> cost = randomCosts(rng, sources);
  const LayerPoints targets = randomLayer(rng, 100, metric, &sources, D);
  layered::Sources S = layered::gatherSources(sources, cost, with_steps, D);
  S.slack = layered::screenSlack<M>(sources, targets, D);
  const tile::SourceArrays A = S.arrays();
  const layered::PlainSources P(sources, cost, with_steps, D);
  const tile::SourceArrays PA = P.arrays();
  std::vector<uint32_t> order(targets.features.size());
  std::iota(order.begin(), order.end(), 0u);
  layered::kdOrder(targets.features, order.data(), static_cast<uint32_t>(order.size()), D);
  const tile::DimKernels& base = tile::baseline::kernels<M>().forDims(D);
  for (const Isa& isa : fasterIsas<M>(D)) {
    const tile::DimKernels& fast = *isa.kernels;
    for (size_t first = 0; first < order.size(); first += tile::kTile) {
      const int count = static_cast<int>(std::min<size_t>(tile::kTile, order.size() - first));
      const std::string where = std::string(isa.name) + " tile at " + std::to_string(first);
      layered::TileJob J;
      layered::loadTile<D>(targets, order.data() + first, count, with_steps, J);
      std::vector<double> bound_base(S.lo[0].size()), bound_fast(S.lo[0].size());
      base.bounds(S.blockArrays(), S.blocks, J.lo, J.hi, bound_base.data());
      fast.bounds(S.blockArrays(), S.blocks, J.lo, J.hi, bound_fast.data());
      ASSERT_EQ(0, std::memcmp(bound_base.data(), bound_fast.data(), S.blocks * sizeof(double))) << where;
      // Blocks in increasing bound, as the relaxation takes them, each run split at an odd source.
      std::vector<uint32_t> blocks(S.blocks);
      std::iota(blocks.begin(), blocks.end(), 0u);
      std::sort(blocks.begin(), blocks.end(), [&](uint32_t x, uint32_t y) { return bound_base[x] < bound_base[y]; });
      tile::TileTargets tb = J.T, tf = J.T;
      for (uint32_t b : blocks) {
        double lo[D], hi[D];
        for (int k = 0; k < D; ++k) lo[k] = S.lo[k][b], hi[k] = S.hi[k][b];
        const bool may = base.may_improve(tb, lo, hi, S.min_cost[b]);
        ASSERT_EQ(may, fast.may_improve(tf, lo, hi, S.min_cost[b])) << where << " block " << b;
        ++(may ? seen.improvable : seen.not_improvable);
        const uint32_t begin = b * tile::kBlock, end = std::min(S.n, begin + tile::kBlock);
        const uint32_t mid = begin + static_cast<uint32_t>(rng() % (end - begin + 1));
        for (auto [from, to] : {std::pair{begin, mid}, std::pair{mid, end}}) {
          base.relax(tb, A, from, to, max_step);
          fast.relax(tf, A, from, to, max_step);
          expectSameLanes(tb, tf, where + " block " + std::to_string(b));
        }
      }
      tile::TileTargets pb = J.T, pf = J.T;
      base.all_pairs(pb, PA, 0, static_cast<uint32_t>(P.cost.size()), max_step);
      fast.all_pairs(pf, PA, 0, static_cast<uint32_t>(P.cost.size()), max_step);
      expectSameLanes(pb, pf, where + " all pairs");
      for (int g = 0; g < count; ++g) {
        const uint32_t v = order[first + g];
        double best;
        int64_t pred;
        bruteForce(sources, cost, targets.features[v], targets.steps[v], metric, D, max_step, best, pred);
        ASSERT_EQ(0, std::memcmp(&best, &tb.best[g], sizeof best)) << where << " lane " << g;
        ASSERT_EQ(pred, tb.pred[g]) << where << " lane " << g;
        ASSERT_EQ(0, std::memcmp(&best, &pb.best[g], sizeof best)) << where << " lane " << g;
        ASSERT_EQ(pred, pb.pred[g]) << where << " lane " << g;
        seen.reached += pred >= 0;
        double free_best;
        int64_t free_pred;
        bruteForce(sources, cost, targets.features[v], targets.steps[v], metric, D, -1, free_best, free_pred);
        seen.steps_mattered += free_pred != pred;
      }
    }
  }
}

}  // namespace

TEST(TileKernels, EveryInstructionSetEqualsTheBaselineInEveryDimension) {
  if (fasterIsas<AnglesMetric>(6).empty()) GTEST_SKIP() << "this CPU runs the baseline kernels only";
  std::mt19937_64 rng(6061);
  for (int dims : {2, 4, 6, 8, 10})
    for (int with_steps = 0; with_steps < 2; ++with_steps) {
      SCOPED_TRACE("dims " + std::to_string(dims) + (with_steps ? " with max_step" : ""));
      Seen seen;
      withFeatureDims(dims, [&](auto d) {
        checkKernels<AnglesMetric, decltype(d)::value>(rng, with_steps, seen);
        checkKernels<ActuatorMetric, decltype(d)::value>(rng, with_steps, seen);
      });
      EXPECT_GT(seen.improvable, 0);
      EXPECT_GT(seen.not_improvable, 0);  // some blocks' bounds were beyond every lane's best
      EXPECT_GT(seen.reached, 0);
      if (with_steps) {
        EXPECT_GT(seen.steps_mattered, 0);  // max_step kept the nearest source from some lanes
      }
    }
}
