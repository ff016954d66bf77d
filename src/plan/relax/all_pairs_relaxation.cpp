#include "roadmap/layered_relaxation.h"

#include <algorithm>
#include <limits>

#include "tile_kernels.h"

namespace roadmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

uint64_t packedSteps(const GridSteps& s) {
  uint64_t p = 0;
  for (int k = 0; k < 6; ++k) p |= static_cast<uint64_t>(static_cast<uint8_t>(s[k])) << (8 * k);
  return p;
}

// The finite-cost sources in index order (the all-pairs kernels' tie rule needs it), by dimension.
struct PlainSources {
  std::vector<double> s[6], cost;
  std::vector<int64_t> id;
  std::vector<uint64_t> steps;

  PlainSources(const LayerPoints& layer, const std::vector<double>& source_cost, bool use_steps) {
    for (size_t u = 0; u < source_cost.size(); ++u) {
      if (!(source_cost[u] < kInf)) continue;
      for (int k = 0; k < 6; ++k) s[k].push_back(layer.features[u].v[k]);
      cost.push_back(source_cost[u]);
      id.push_back(static_cast<int64_t>(u));
      if (use_steps) steps.push_back(packedSteps(layer.steps[u]));
    }
  }
  tile::SourceArrays arrays() const {
    tile::SourceArrays a{};
    for (int k = 0; k < 6; ++k) a.s[k] = s[k].data();
    a.cost = cost.data();
    a.id = id.data();
    a.steps = steps.empty() ? nullptr : steps.data();
    return a;
  }
};

// Targets [first, first + count) into a tile; the lanes past count repeat the last target.
void loadPlainTile(const LayerPoints& targets, size_t first, int count, bool use_steps, tile::TileTargets& T) {
  for (int g = 0; g < tile::kTile; ++g) {
    const size_t v = first + static_cast<size_t>(std::min(g, count - 1));
    for (int k = 0; k < 6; ++k) T.t[k][g] = targets.features[v].v[k];
    T.best[g] = kInf;
    T.pred[g] = -1;
    T.steps[g] = use_steps ? packedSteps(targets.steps[v]) : 0;
  }
}

}  // namespace

// Every pair, vectorized over targets by the tile kernels without their screen. Tiles of
// targets are independent tasks, so the result does not depend on the thread count.
bool relaxLayerAllPairs(const LayerPoints& sources, const std::vector<double>& source_cost,
                        const LayerPoints& targets, const RelaxationControl& control, RelaxationOutput& out) {
  const size_t nt = targets.features.size();
  out.cost.assign(nt, kInf);
  out.pred.assign(nt, -1);
  out.evaluations = 0;
  const bool use_steps = control.max_step.has_value();
  const PlainSources S(sources, source_cost, use_steps);
  const uint32_t ns = static_cast<uint32_t>(S.cost.size());
  if (ns == 0 || nt == 0) return true;
  const tile::Kernels& K = tile::kernelsForThisCpu();
  const auto kernel = control.metric == Metric::Angles ? K.all_pairs_angles : K.all_pairs_actuator;
  const tile::SourceArrays A = S.arrays();
  const int max_step = control.max_step.value_or(-1);
  runTasks(control.pool, (nt + tile::kTile - 1) / tile::kTile, [&](size_t t) {
    const size_t first = t * tile::kTile;
    const int count = static_cast<int>(std::min<size_t>(tile::kTile, nt - first));
    tile::TileTargets T;
    loadPlainTile(targets, first, count, use_steps, T);
    kernel(T, A, 0, ns, max_step);
    for (int g = 0; g < count; ++g) {
      out.cost[first + g] = T.best[g];
      out.pred[first + g] = static_cast<int32_t>(T.pred[g]);
    }
  });
  out.evaluations = static_cast<uint64_t>(ns) * nt;  // every pair is computed, max_step or not
  return true;
}

}  // namespace roadmap
