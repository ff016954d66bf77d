#include <algorithm>

#include "tiled_relaxation_impl.h"

namespace roadmap {

namespace layered {

PlainSources::PlainSources(const LayerPoints& layer, const std::vector<double>& source_cost, bool use_steps, int dims) {
  const int words = use_steps ? tile::stepWords(dims) : 0;
  for (size_t u = 0; u < source_cost.size(); ++u) {
    if (!(source_cost[u] < kInf)) continue;
    for (int k = 0; k < dims; ++k) s[k].push_back(layer.features[u].v[k]);
    cost.push_back(source_cost[u]);
    id.push_back(static_cast<int64_t>(u));
    for (int w = 0; w < words; ++w) steps[w].push_back(packSteps(layer.steps[u], dims, w));
  }
}

tile::SourceArrays PlainSources::arrays() const {
  tile::SourceArrays a{};
  for (int k = 0; k < kMaxFeatureDims; ++k) a.s[k] = s[k].data();
  a.cost = cost.data();
  a.id = id.data();
  for (int w = 0; w < tile::kStepWords; ++w) a.steps[w] = steps[w].empty() ? nullptr : steps[w].data();
  return a;
}

void loadPlainTile(const LayerPoints& targets, size_t first, int count, bool use_steps, int dims,
                   tile::TileTargets& T) {
  for (int g = 0; g < tile::kTile; ++g) {
    const size_t v = first + static_cast<size_t>(std::min(g, count - 1));
    for (int k = 0; k < dims; ++k) T.t[k][g] = targets.features[v].v[k];
    T.best[g] = kInf;
    T.pred[g] = -1;
    for (int w = 0; w < tile::stepWords(dims); ++w)
      T.steps[w][g] = use_steps ? packSteps(targets.steps[v], dims, w) : 0;
  }
}

}  // namespace layered

bool relaxLayerAllPairs(const LayerPoints& sources, const std::vector<double>& source_cost, const LayerPoints& targets,
                        const RelaxationControl& control, RelaxationOutput& out) {
  return withMetric(control.metric, [&](auto m) {
    return layered::relaxLayerAllPairsFor<decltype(m)>(sources, source_cost, targets, control, out);
  });
}

}  // namespace roadmap
