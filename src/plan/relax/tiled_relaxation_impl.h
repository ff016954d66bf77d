// The layered relaxation as templates over the metric traits M (metric.h), private to the
// relax room: relaxLayerTiled and relaxLayerAllPairs (layered_relaxation.h) pick M once with
// withMetric and call relaxLayerTiledFor<M> / relaxLayerAllPairsFor<M>, which pick the dimension
// D = control.feature_dims once with withFeatureDims. A metric needs its kernels instantiated
// (tile::kernelsFor<M>, tile_kernels_<isa>.cpp) to use these.
#pragma once

#include <algorithm>
#include <array>
#include <cfloat>
#include <cstring>
#include <numeric>
#include <vector>

#include "roadmap/relax/layered_relaxation.h"
#include "tile_kernels.h"

namespace roadmap::layered {

using tile::kBlock;
using tile::kTile;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr size_t kTilesPerTask = 4;

// Order-preserving map of a float to an unsigned integer.
inline uint32_t orderedBits(float x) {
  uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

// A float not above x, for x >= 0: the relative step covers the rounding to float.
inline float floatBelow(double x) { return static_cast<float>(x * (1.0 - 1e-6)); }

// Orders idx[0, n) by recursive median splits along the widest of the first dims coordinates
// (tiled_relaxation.cpp).
void kdOrder(const std::vector<Feature>& f, uint32_t* idx, uint32_t n, int dims);

// Word `word` of the first dims grid indices, packed as tile::TileTargets::steps.
uint64_t packSteps(const GridSteps& s, int dims, int word);

// The finite-cost sources in k-d order, coordinates by dimension, with the boxes of their blocks.
// The first dims coordinates are filled.
struct Sources {
  uint32_t n = 0, blocks = 0;
  std::vector<double> s[kMaxFeatureDims], cost;
  std::vector<float> sf[kMaxFeatureDims], cost_f;
  double slack = 0;
  std::vector<int64_t> id;
  std::vector<uint32_t> position;  // of each source layer index in this order
  std::vector<uint64_t> steps[tile::kStepWords];
  std::vector<double> lo[kMaxFeatureDims], hi[kMaxFeatureDims], min_cost;  // per block, padded to a multiple of 8
  // Per block: the lowest grid index per coordinate at [k], the highest at [kMaxFeatureDims + k].
  std::vector<std::array<int8_t, 2 * kMaxFeatureDims>> jbox;

  tile::SourceArrays arrays() const {
    tile::SourceArrays a{};
    for (int k = 0; k < kMaxFeatureDims; ++k) a.s[k] = s[k].data(), a.sf[k] = sf[k].data();
    a.cost = cost.data();
    a.cost_f = cost_f.data();
    a.slack = slack;
    a.id = id.data();
    for (int w = 0; w < tile::kStepWords; ++w) a.steps[w] = steps[w].empty() ? nullptr : steps[w].data();
    return a;
  }
  tile::BlockArrays blockArrays() const {
    tile::BlockArrays a{};
    for (int k = 0; k < kMaxFeatureDims; ++k) a.lo[k] = lo[k].data(), a.hi[k] = hi[k].data();
    a.min_cost = min_cost.data();
    return a;
  }
};

// The sources of finite cost in the layer's tile order (computed here if the layer has none).
Sources gatherSources(const LayerPoints& layer, const std::vector<double>& cost, bool use_steps, int dims);

// The largest magnitude of any of the first dims coordinates of the two layers.
double largestMagnitude(const LayerPoints& a, const LayerPoints& b, int dims);

// Bound on |float distance - double distance| for every pair of the two layers, times the
// smallest integer not below sqrt(dims) (3 for 6 coordinates). Per coordinate: each feature rounds
// to float by at most u |x| (u = 2^-24), their difference by u |d| with |d| <=
// min(M::kDifferenceBound, 2 max|x|); a wrap (periodic coordinate) adds the float 2 pi's offset
// and one more rounding, 4 pi u. The largest over the coordinates.
template <class M>
double screenSlack(const LayerPoints& a, const LayerPoints& b, int dims) {
  const double max_abs = largestMagnitude(a, b, dims);
  const double u = 0x1.0p-24;
  const double diff = std::min(M::kDifferenceBound, 2 * max_abs);
  double per_coordinate = 0;
  for (int k = 0; k < dims; ++k)
    per_coordinate = std::max(per_coordinate, 2 * u * max_abs + u * diff + (M::periodic(k) ? 4 * M_PI * u : 0.0));
  int root = 1;
  while (root * root < dims) ++root;
  return root * per_coordinate + 1e-12;
}

// Rounding in the bound and in the weights differs by a few ulps: prune only beyond that.
inline bool beyond(double bound, double best) { return bound - 1e-12 * bound - 1e-15 > best; }

struct TileJob {
  tile::TileTargets T;
  double lo[kMaxFeatureDims], hi[kMaxFeatureDims];
  int8_t jlo[kMaxFeatureDims], jhi[kMaxFeatureDims];
  int count;
};

// The targets order[0, count) into a tile (the lanes past count repeat the last), with the boxes
// of their first D coordinates.
template <int D>
void loadTile(const LayerPoints& targets, const uint32_t* order, int count, bool use_steps, TileJob& J) {
  J.count = count;
  for (int k = 0; k < D; ++k) J.lo[k] = kInf, J.hi[k] = -kInf, J.jlo[k] = 127, J.jhi[k] = -128;
  for (int g = 0; g < kTile; ++g) {
    const uint32_t v = order[std::min(g, count - 1)];
    for (int k = 0; k < D; ++k) {
      const double x = targets.features[v].v[k];
      J.T.t[k][g] = x;
      J.T.tf[k][g] = static_cast<float>(x);
      J.lo[k] = std::min(J.lo[k], x);
      J.hi[k] = std::max(J.hi[k], x);
      if (use_steps) {
        J.jlo[k] = std::min(J.jlo[k], targets.steps[v][k]);
        J.jhi[k] = std::max(J.jhi[k], targets.steps[v][k]);
      }
    }
    J.T.best[g] = kInf;
    J.T.pred[g] = -1;
    for (int w = 0; w < tile::stepWords(D); ++w) J.T.steps[w][g] = use_steps ? packSteps(targets.steps[v], D, w) : 0;
  }
}

template <int D>
bool stepsApart(const std::array<int8_t, 2 * kMaxFeatureDims>& box, const TileJob& J, int max_step) {
  for (int k = 0; k < D; ++k)
    if (box[k] - J.jhi[k] > max_step || J.jlo[k] - box[kMaxFeatureDims + k] > max_step) return true;
  return false;
}

inline double worstBest(const TileJob& J) {
  double w = -kInf;
  for (int g = 0; g < J.count; ++g) w = std::max(w, J.T.best[g]);
  return w;
}

// Relaxes one tile: first the block of smallest bound, which makes the tile's worst best
// finite; then the blocks not beyond it, in increasing bound. bound and open: scratch of at
// least S.lo[0].size() and S.blocks entries.
template <int D>
uint64_t relaxTile(const Sources& S, const tile::DimKernels& K, const RelaxationControl& control, TileJob& J,
                   std::vector<double>& bound, uint64_t* open, uint32_t* hints, int hint_count) {
  const int max_step = control.max_step.value_or(-1);
  K.bounds(S.blockArrays(), S.blocks, J.lo, J.hi, bound.data());
  if (max_step >= 0)
    for (uint32_t b = 0; b < S.blocks; ++b)
      if (stepsApart<D>(S.jbox[b], J, max_step)) bound[b] = kInf;
  const auto relax = K.relax;
  const tile::SourceArrays A = S.arrays();
  uint64_t evals = 0;
  auto run = [&](uint32_t b) {
    const uint32_t begin = b * kBlock, end = std::min(S.n, begin + kBlock);
    relax(J.T, A, begin, end, max_step);
    evals += static_cast<uint64_t>(end - begin) * J.count;
  };
  // First the blocks that held the previous tile's winners (it lies next to this one in k-d
  // order), or else the block of smallest bound; then every block that may still improve.
  const uint32_t* hint_end = hints + hint_count;
  if (hint_count == 0) {
    const uint32_t first =
        static_cast<uint32_t>(std::min_element(bound.begin(), bound.begin() + S.blocks) - bound.begin());
    if (!(bound[first] < kInf)) return 0;
    hints[0] = first;
    hint_end = hints + 1;
  }
  for (const uint32_t* h = hints; h != hint_end; ++h)
    if (bound[*h] < kInf) run(*h);
  double upper = worstBest(J);
  const auto may_improve = K.may_improve;
  uint32_t n_open = 0;  // open holds a key per block: (bound as float bits, block)
  for (uint32_t b = 0; b < S.blocks; ++b) {
    if (!(bound[b] < kInf) || beyond(bound[b], upper) || std::find<const uint32_t*>(hints, hint_end, b) != hint_end)
      continue;
    open[n_open++] = (static_cast<uint64_t>(orderedBits(floatBelow(bound[b]))) << 32) | b;
  }
  std::sort(open, open + n_open);  // by bound, rounded down to a float
  for (uint32_t o = 0; o < n_open; ++o) {
    const uint32_t b = static_cast<uint32_t>(open[o]);
    if (beyond(bound[b], upper)) continue;
    double lo[D], hi[D];
    for (int k = 0; k < D; ++k) lo[k] = S.lo[k][b], hi[k] = S.hi[k][b];
    if (!may_improve(J.T, lo, hi, S.min_cost[b])) continue;
    run(b);
    upper = worstBest(J);
  }
  return evals;
}

// Tiles of targets against blocks of sources (layered_relaxation.h), with M's kernels of dimension D.
template <class M, int D>
bool relaxLayerTiledForDims(const LayerPoints& sources, const std::vector<double>& source_cost,
                            const LayerPoints& targets, const RelaxationControl& control, RelaxationOutput& out) {
  const size_t nt = targets.features.size();
  out.reset(nt);
  const bool use_steps = control.max_step.has_value();
  Sources S = gatherSources(sources, source_cost, use_steps, D);
  if (S.n == 0 || nt == 0) return true;
  S.slack = screenSlack<M>(sources, targets, D);
  std::vector<uint32_t>& order = out.target_order;
  if (targets.order.empty()) {
    order.resize(nt);
    std::iota(order.begin(), order.end(), 0u);
    kdOrder(targets.features, order.data(), static_cast<uint32_t>(nt), D);
  } else {
    order = targets.order;
  }
  const tile::DimKernels& K = tile::kernelsFor<M>().forDims(D);
  const size_t tiles = (nt + kTile - 1) / kTile, tasks = (tiles + kTilesPerTask - 1) / kTilesPerTask;
  std::atomic<uint64_t> evaluations{0};
  std::atomic<bool> cancelled{false};
  runTasks(control.pool, tasks, [&](size_t task) {
    if (cancelled.load(std::memory_order_relaxed)) return;
    if (control.deadline.expired()) {
      cancelled = true;
      return;
    }
    std::vector<double> bound(S.lo[0].size());
    std::vector<uint64_t> open(S.blocks);
    uint32_t hints[kTile];
    int hint_count = 0;
    TileJob J;
    uint64_t evals = 0;
    for (size_t t = task * kTilesPerTask; t < std::min(tiles, (task + 1) * kTilesPerTask); ++t) {
      const int count = static_cast<int>(std::min<size_t>(kTile, nt - t * kTile));
      loadTile<D>(targets, order.data() + t * kTile, count, use_steps, J);
      evals += relaxTile<D>(S, K, control, J, bound, open.data(), hints, hint_count);
      hint_count = 0;
      for (int g = 0; g < count; ++g) {
        const uint32_t v = order[t * kTile + g];
        out.cost[v] = J.T.best[g];
        out.pred[v] = static_cast<int32_t>(J.T.pred[g]);
        if (J.T.pred[g] < 0) continue;
        const uint32_t block = S.position[J.T.pred[g]] / kBlock;
        if (std::find(hints, hints + hint_count, block) == hints + hint_count) hints[hint_count++] = block;
      }
    }
    evaluations += evals;
  });
  out.evaluations = evaluations.load();
  return !cancelled.load();
}

template <class M>
bool relaxLayerTiledFor(const LayerPoints& sources, const std::vector<double>& source_cost, const LayerPoints& targets,
                        const RelaxationControl& control, RelaxationOutput& out) {
  return withFeatureDims(control.feature_dims, [&](auto dims) {
    return relaxLayerTiledForDims<M, decltype(dims)::value>(sources, source_cost, targets, control, out);
  });
}

// The finite-cost sources in index order (the all-pairs kernels' tie rule needs it), by dimension.
struct PlainSources {
  std::vector<double> s[kMaxFeatureDims], cost;
  std::vector<int64_t> id;
  std::vector<uint64_t> steps[tile::kStepWords];

  PlainSources(const LayerPoints& layer, const std::vector<double>& source_cost, bool use_steps, int dims);
  tile::SourceArrays arrays() const;
};

// Targets [first, first + count) into a tile; the lanes past count repeat the last target.
void loadPlainTile(const LayerPoints& targets, size_t first, int count, bool use_steps, int dims, tile::TileTargets& T);

// Every pair, vectorized over targets by the tile kernels without their screen. Tiles of
// targets are independent tasks, so the result does not depend on the thread count.
template <class M>
bool relaxLayerAllPairsFor(const LayerPoints& sources, const std::vector<double>& source_cost,
                           const LayerPoints& targets, const RelaxationControl& control, RelaxationOutput& out) {
  const int dims = withFeatureDims(control.feature_dims, [](auto d) { return decltype(d)::value; });
  const size_t nt = targets.features.size();
  out.reset(nt);
  const bool use_steps = control.max_step.has_value();
  const PlainSources S(sources, source_cost, use_steps, dims);
  const uint32_t ns = static_cast<uint32_t>(S.cost.size());
  if (ns == 0 || nt == 0) return true;
  const auto kernel = tile::kernelsFor<M>().forDims(dims).all_pairs;
  const tile::SourceArrays A = S.arrays();
  const int max_step = control.max_step.value_or(-1);
  runTasks(control.pool, (nt + tile::kTile - 1) / tile::kTile, [&](size_t t) {
    const size_t first = t * tile::kTile;
    const int count = static_cast<int>(std::min<size_t>(tile::kTile, nt - first));
    tile::TileTargets T;
    loadPlainTile(targets, first, count, use_steps, dims, T);
    kernel(T, A, 0, ns, max_step);
    for (int g = 0; g < count; ++g) {
      out.cost[first + g] = T.best[g];
      out.pred[first + g] = static_cast<int32_t>(T.pred[g]);
    }
  });
  out.evaluations = static_cast<uint64_t>(ns) * nt;  // every pair is computed, max_step or not
  return true;
}

}  // namespace roadmap::layered
