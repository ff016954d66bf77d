// The layered relaxation step in tiles: targets in groups of kTile, sources in blocks of
// kBlock, both in k-d order so that each group and each block is compact. A (tile, block)
// pair is skipped when the block's minimum cost plus the distance between the two boxes
// cannot beat the worst best of the tile; otherwise a vector kernel computes all its weights.
// The per-metric part is in tiled_relaxation_impl.h.
#include "tiled_relaxation_impl.h"

#include <cstdlib>

namespace roadmap {
namespace layered {

// Orders idx[b, e) by recursive median splits along the widest of the first D coordinates (the
// box of every 8th point). Splits fall on multiples of kBlock above kBlock points and of kTile
// below, so every aligned run of kBlock (and of kTile) positions is one subtree. Keys are
// the float coordinate and the index in one integer: a heuristic order, deterministic.
template <int D>
static void kdOrder(const std::vector<float>* fs, uint32_t* idx, std::vector<uint64_t>& keys, uint32_t b, uint32_t e) {
  const uint32_t size = e - b;
  if (size <= kTile) return;
  float lo[D], hi[D];
  for (int k = 0; k < D; ++k) lo[k] = INFINITY, hi[k] = -INFINITY;
  for (uint32_t i = b; i < e; i += 8)
    for (int k = 0; k < D; ++k) {
      lo[k] = std::min(lo[k], fs[k][idx[i]]);
      hi[k] = std::max(hi[k], fs[k][idx[i]]);
    }
  int dim = 0;
  for (int k = 1; k < D; ++k)
    if (hi[k] - lo[k] > hi[dim] - lo[dim]) dim = k;
  for (uint32_t i = b; i < e; ++i) keys[i] = (static_cast<uint64_t>(orderedBits(fs[dim][idx[i]])) << 32) | idx[i];
  const uint32_t g = size > kBlock ? kBlock : kTile;
  const uint32_t mid = b + (size / 2 + g - 1) / g * g;
  std::nth_element(keys.begin() + b, keys.begin() + mid, keys.begin() + e);
  for (uint32_t i = b; i < e; ++i) idx[i] = static_cast<uint32_t>(keys[i]);
  kdOrder<D>(fs, idx, keys, b, mid);
  kdOrder<D>(fs, idx, keys, mid, e);
}

void kdOrder(const std::vector<Feature>& f, uint32_t* idx, uint32_t n, int dims) {
  std::vector<float> fs[kMaxFeatureDims];
  for (int k = 0; k < dims; ++k) {
    fs[k].resize(f.size());
    for (size_t i = 0; i < f.size(); ++i) fs[k][i] = static_cast<float>(f[i].v[k]);
  }
  std::vector<uint64_t> keys(n);
  withFeatureDims(dims, [&](auto d) { kdOrder<decltype(d)::value>(fs, idx, keys, 0, n); });
}

uint64_t packSteps(const GridSteps& s, int dims, int word) {
  uint64_t p = 0;
  for (int k = 8 * word; k < std::min(dims, 8 * word + 8); ++k)
    p |= static_cast<uint64_t>(static_cast<uint8_t>(s[k])) << (8 * (k - 8 * word));
  return p;
}

// The sources of finite cost in the layer's tile order (computed here if the layer has none).
Sources gatherSources(const LayerPoints& layer, const std::vector<double>& cost, bool use_steps, int dims) {
  std::vector<uint32_t> idx;
  if (layer.order.empty()) {
    for (uint32_t s = 0; s < cost.size(); ++s)
      if (cost[s] < kInf) idx.push_back(s);
    kdOrder(layer.features, idx.data(), static_cast<uint32_t>(idx.size()), dims);
  } else {
    for (uint32_t s : layer.order)
      if (cost[s] < kInf) idx.push_back(s);
  }
  Sources S;
  S.n = static_cast<uint32_t>(idx.size());
  for (int k = 0; k < dims; ++k) S.s[k].resize(S.n), S.sf[k].resize(S.n);
  S.cost.resize(S.n);
  S.cost_f.resize(S.n);
  S.id.resize(S.n);
  S.position.assign(cost.size(), UINT32_MAX);
  const int words = use_steps ? tile::stepWords(dims) : 0;
  for (int w = 0; w < words; ++w) S.steps[w].resize(S.n);
  for (uint32_t i = 0; i < S.n; ++i) {
    const uint32_t u = idx[i];
    for (int k = 0; k < dims; ++k) {
      S.s[k][i] = layer.features[u].v[k];
      S.sf[k][i] = static_cast<float>(S.s[k][i]);
    }
    S.cost[i] = cost[u];
    S.cost_f[i] = static_cast<float>(std::min(cost[u], double{FLT_MAX}));  // finite: the screen stays conservative
    S.id[i] = u;
    S.position[u] = i;
    for (int w = 0; w < words; ++w) S.steps[w][i] = packSteps(layer.steps[u], dims, w);
  }
  S.blocks = (S.n + kBlock - 1) / kBlock;
  const uint32_t padded = (S.blocks + 7) / 8 * 8;
  for (int k = 0; k < dims; ++k) S.lo[k].assign(padded, kInf), S.hi[k].assign(padded, -kInf);
  S.min_cost.assign(padded, kInf);
  std::array<int8_t, 2 * kMaxFeatureDims> empty_box;
  std::fill(empty_box.begin(), empty_box.begin() + kMaxFeatureDims, int8_t{127});
  std::fill(empty_box.begin() + kMaxFeatureDims, empty_box.end(), int8_t{-128});
  S.jbox.assign(S.blocks, empty_box);
  for (uint32_t i = 0; i < S.n; ++i) {
    const uint32_t b = i / kBlock;
    for (int k = 0; k < dims; ++k) {
      S.lo[k][b] = std::min(S.lo[k][b], S.s[k][i]);
      S.hi[k][b] = std::max(S.hi[k][b], S.s[k][i]);
      if (use_steps) {
        S.jbox[b][k] = std::min(S.jbox[b][k], layer.steps[idx[i]][k]);
        S.jbox[b][kMaxFeatureDims + k] = std::max(S.jbox[b][kMaxFeatureDims + k], layer.steps[idx[i]][k]);
      }
    }
    S.min_cost[b] = std::min(S.min_cost[b], S.cost[i]);
  }
  return S;
}

double largestMagnitude(const LayerPoints& a, const LayerPoints& b, int dims) {
  double max_abs = 0;
  for (const LayerPoints* p : {&a, &b})
    for (const Feature& f : p->features)
      for (int k = 0; k < dims; ++k) max_abs = std::max(max_abs, std::abs(f.v[k]));
  return max_abs;
}

}  // namespace layered

bool relaxLayerTiled(const LayerPoints& sources, const std::vector<double>& source_cost, const LayerPoints& targets,
                     const RelaxationControl& control, RelaxationOutput& out) {
  return withMetric(control.metric, [&](auto m) {
    return layered::relaxLayerTiledFor<decltype(m)>(sources, source_cost, targets, control, out);
  });
}

namespace tile {
Isa isaOfThisCpu() {
  static const Isa chosen = [] {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512vl"))
      return Isa::Avx512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return Isa::Avx2;  // built with -mfma
    return Isa::Baseline;
  }();
  return chosen;
}
}  // namespace tile

}  // namespace roadmap
