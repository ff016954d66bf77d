// The layered relaxation step in tiles: targets in groups of kTile, sources in blocks of
// kBlock, both in k-d order so that each group and each block is compact. A (tile, block)
// pair is skipped when the block's minimum cost plus the distance between the two boxes
// cannot beat the worst best of the tile; otherwise a vector kernel computes all its weights.
#include "roadmap/layered_relaxation.h"

#include <algorithm>
#include <cfloat>
#include <cstring>
#include <cstdlib>
#include <numeric>

#include "tile_kernels.h"

namespace roadmap {
namespace {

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

// Orders idx[b, e) by recursive median splits along the widest coordinate (the box of
// every 8th point). Splits fall on multiples of kBlock above kBlock points and of kTile
// below, so every aligned run of kBlock (and of kTile) positions is one subtree. Keys are
// the float coordinate and the index in one integer: a heuristic order, deterministic.
void kdOrder(const std::vector<float>* fs, uint32_t* idx, std::vector<uint64_t>& keys, uint32_t b, uint32_t e) {
  const uint32_t size = e - b;
  if (size <= kTile) return;
  float lo[6], hi[6];
  for (int k = 0; k < 6; ++k) lo[k] = INFINITY, hi[k] = -INFINITY;
  for (uint32_t i = b; i < e; i += 8)
    for (int k = 0; k < 6; ++k) {
      lo[k] = std::min(lo[k], fs[k][idx[i]]);
      hi[k] = std::max(hi[k], fs[k][idx[i]]);
    }
  int dim = 0;
  for (int k = 1; k < 6; ++k)
    if (hi[k] - lo[k] > hi[dim] - lo[dim]) dim = k;
  for (uint32_t i = b; i < e; ++i) keys[i] = (static_cast<uint64_t>(orderedBits(fs[dim][idx[i]])) << 32) | idx[i];
  const uint32_t g = size > kBlock ? kBlock : kTile;
  const uint32_t mid = b + (size / 2 + g - 1) / g * g;
  std::nth_element(keys.begin() + b, keys.begin() + mid, keys.begin() + e);
  for (uint32_t i = b; i < e; ++i) idx[i] = static_cast<uint32_t>(keys[i]);
  kdOrder(fs, idx, keys, b, mid);
  kdOrder(fs, idx, keys, mid, e);
}

void kdOrder(const std::vector<Feature>& f, uint32_t* idx, uint32_t n) {
  std::vector<float> fs[6];
  for (int k = 0; k < 6; ++k) {
    fs[k].resize(f.size());
    for (size_t i = 0; i < f.size(); ++i) fs[k][i] = static_cast<float>(f[i].v[k]);
  }
  std::vector<uint64_t> keys(n);
  kdOrder(fs, idx, keys, 0, n);
}

uint64_t packSteps(const GridSteps& s) {
  uint64_t p = 0;
  for (int k = 0; k < 6; ++k) p |= static_cast<uint64_t>(static_cast<uint8_t>(s[k])) << (8 * k);
  return p;
}

// The finite-cost sources in k-d order, coordinates by dimension, with the boxes of their blocks.
struct Sources {
  uint32_t n = 0, blocks = 0;
  std::vector<double> s[6], cost;
  std::vector<float> sf[6], cost_f;
  double slack = 0;
  std::vector<int64_t> id;
  std::vector<uint32_t> position;  // of each source layer index in this order
  std::vector<uint64_t> steps;
  std::vector<double> lo[6], hi[6], min_cost;  // per block, padded to a multiple of 8
  std::vector<std::array<int8_t, 12>> jbox;    // per block: lowest then highest grid index per coordinate

  tile::SourceArrays arrays() const {
    tile::SourceArrays a{};
    for (int k = 0; k < 6; ++k) a.s[k] = s[k].data(), a.sf[k] = sf[k].data();
    a.cost = cost.data();
    a.cost_f = cost_f.data();
    a.slack = slack;
    a.id = id.data();
    a.steps = steps.empty() ? nullptr : steps.data();
    return a;
  }
  tile::BlockArrays blockArrays() const {
    tile::BlockArrays a{};
    for (int k = 0; k < 6; ++k) a.lo[k] = lo[k].data(), a.hi[k] = hi[k].data();
    a.min_cost = min_cost.data();
    return a;
  }
};

// The sources of finite cost in the layer's tile order (computed here if the layer has none).
Sources gatherSources(const LayerPoints& layer, const std::vector<double>& cost, bool use_steps) {
  std::vector<uint32_t> idx;
  if (layer.order.empty()) {
    for (uint32_t s = 0; s < cost.size(); ++s)
      if (cost[s] < kInf) idx.push_back(s);
    kdOrder(layer.features, idx.data(), static_cast<uint32_t>(idx.size()));
  } else {
    for (uint32_t s : layer.order)
      if (cost[s] < kInf) idx.push_back(s);
  }
  Sources S;
  S.n = static_cast<uint32_t>(idx.size());
  for (int k = 0; k < 6; ++k) S.s[k].resize(S.n), S.sf[k].resize(S.n);
  S.cost.resize(S.n);
  S.cost_f.resize(S.n);
  S.id.resize(S.n);
  S.position.assign(cost.size(), UINT32_MAX);
  if (use_steps) S.steps.resize(S.n);
  for (uint32_t i = 0; i < S.n; ++i) {
    const uint32_t u = idx[i];
    for (int k = 0; k < 6; ++k) {
      S.s[k][i] = layer.features[u].v[k];
      S.sf[k][i] = static_cast<float>(S.s[k][i]);
    }
    S.cost[i] = cost[u];
    S.cost_f[i] = static_cast<float>(std::min(cost[u], double{FLT_MAX}));  // finite: the screen stays conservative
    S.id[i] = u;
    S.position[u] = i;
    if (use_steps) S.steps[i] = packSteps(layer.steps[u]);
  }
  S.blocks = (S.n + kBlock - 1) / kBlock;
  const uint32_t padded = (S.blocks + 7) / 8 * 8;
  for (int k = 0; k < 6; ++k) S.lo[k].assign(padded, kInf), S.hi[k].assign(padded, -kInf);
  S.min_cost.assign(padded, kInf);
  S.jbox.assign(S.blocks, {127, 127, 127, 127, 127, 127, -128, -128, -128, -128, -128, -128});
  for (uint32_t i = 0; i < S.n; ++i) {
    const uint32_t b = i / kBlock;
    for (int k = 0; k < 6; ++k) {
      S.lo[k][b] = std::min(S.lo[k][b], S.s[k][i]);
      S.hi[k][b] = std::max(S.hi[k][b], S.s[k][i]);
      if (use_steps) {
        S.jbox[b][k] = std::min(S.jbox[b][k], layer.steps[idx[i]][k]);
        S.jbox[b][6 + k] = std::max(S.jbox[b][6 + k], layer.steps[idx[i]][k]);
      }
    }
    S.min_cost[b] = std::min(S.min_cost[b], S.cost[i]);
  }
  return S;
}

// Bound on |float distance - double distance| for every pair of the two layers, times 3
// (more than sqrt 6, the six coordinates). Per coordinate: each feature rounds to float by at
// most u |x| (u = 2^-24), their difference by u |d|; a wrap adds the float 2 pi's offset and
// one more rounding, 4 pi u.
double screenSlack(const LayerPoints& a, const LayerPoints& b, Metric metric) {
  double max_abs = 0;
  for (const LayerPoints* p : {&a, &b})
    for (const Feature& f : p->features)
      for (double x : f.v) max_abs = std::max(max_abs, std::abs(x));
  const double u = 0x1.0p-24;
  const double diff = metric == Metric::Angles ? 2 * M_PI : 2 * max_abs;
  const double per_coordinate = 2 * u * max_abs + u * diff + (metric == Metric::Angles ? 4 * M_PI * u : 0.0);
  return 3 * per_coordinate + 1e-12;
}

// Rounding in the bound and in the weights differs by a few ulps: prune only beyond that.
inline bool beyond(double bound, double best) { return bound - 1e-12 * bound - 1e-15 > best; }

struct TileJob {
  tile::TileTargets T;
  double lo[6], hi[6];
  int8_t jlo[6], jhi[6];
  int count;
};

void loadTile(const LayerPoints& targets, const uint32_t* order, int count, bool use_steps, TileJob& J) {
  J.count = count;
  for (int k = 0; k < 6; ++k) J.lo[k] = kInf, J.hi[k] = -kInf, J.jlo[k] = 127, J.jhi[k] = -128;
  for (int g = 0; g < kTile; ++g) {
    const uint32_t v = order[std::min(g, count - 1)];
    for (int k = 0; k < 6; ++k) {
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
    J.T.steps[g] = use_steps ? packSteps(targets.steps[v]) : 0;
  }
}

bool stepsApart(const std::array<int8_t, 12>& box, const TileJob& J, int max_step) {
  for (int k = 0; k < 6; ++k)
    if (box[k] - J.jhi[k] > max_step || J.jlo[k] - box[6 + k] > max_step) return true;
  return false;
}

double worstBest(const TileJob& J) {
  double w = -kInf;
  for (int g = 0; g < J.count; ++g) w = std::max(w, J.T.best[g]);
  return w;
}

// Relaxes one tile: first the block of smallest bound, which makes the tile's worst best
// finite; then the blocks not beyond it, in increasing bound.
uint64_t relaxTile(const Sources& S, const tile::Kernels& K, const RelaxationControl& control, TileJob& J,
                   std::vector<double>& bound, uint32_t* hints, int hint_count) {
  const bool angles = control.metric == Metric::Angles;
  const int max_step = control.max_step.value_or(-1);
  (angles ? K.bounds_angles : K.bounds_actuator)(S.blockArrays(), S.blocks, J.lo, J.hi, bound.data());
  if (max_step >= 0)
    for (uint32_t b = 0; b < S.blocks; ++b)
      if (stepsApart(S.jbox[b], J, max_step)) bound[b] = kInf;
  const auto relax = angles ? K.relax_angles : K.relax_actuator;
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
    const uint32_t first = static_cast<uint32_t>(std::min_element(bound.begin(), bound.begin() + S.blocks) - bound.begin());
    if (!(bound[first] < kInf)) return 0;
    hints[0] = first;
    hint_end = hints + 1;
  }
  for (const uint32_t* h = hints; h != hint_end; ++h)
    if (bound[*h] < kInf) run(*h);
  double upper = worstBest(J);
  const auto may_improve = angles ? K.may_improve_angles : K.may_improve_actuator;
  uint64_t open[4096];
  uint32_t n_open = 0;
  for (uint32_t b = 0; b < S.blocks; ++b) {
    if (!(bound[b] < kInf) || beyond(bound[b], upper) || std::find<const uint32_t*>(hints, hint_end, b) != hint_end) continue;
    open[n_open++] = (static_cast<uint64_t>(orderedBits(floatBelow(bound[b]))) << 32) | b;
  }
  std::sort(open, open + n_open);  // by bound, rounded down to a float
  for (uint32_t o = 0; o < n_open; ++o) {
    const uint32_t b = static_cast<uint32_t>(open[o]);
    if (beyond(bound[b], upper)) continue;
    double lo[6], hi[6];
    for (int k = 0; k < 6; ++k) lo[k] = S.lo[k][b], hi[k] = S.hi[k][b];
    if (!may_improve(J.T, lo, hi, S.min_cost[b])) continue;
    run(b);
    upper = worstBest(J);
  }
  return evals;
}

}  // namespace

bool relaxLayerTiled(const LayerPoints& sources, const std::vector<double>& source_cost, const LayerPoints& targets,
                     const RelaxationControl& control, RelaxationOutput& out) {
  const size_t nt = targets.features.size();
  out.cost.assign(nt, kInf);
  out.pred.assign(nt, -1);
  out.evaluations = 0;
  const bool use_steps = control.max_step.has_value();
  Sources S = gatherSources(sources, source_cost, use_steps);
  if (S.n == 0 || nt == 0) return true;
  S.slack = screenSlack(sources, targets, control.metric);
  std::vector<uint32_t>& order = out.target_order;
  if (targets.order.empty()) {
    order.resize(nt);
    std::iota(order.begin(), order.end(), 0u);
    kdOrder(targets.features, order.data(), static_cast<uint32_t>(nt));
  } else {
    order = targets.order;
  }
  const tile::Kernels& K = tile::kernelsForThisCpu();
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
    uint32_t hints[kTile];
    int hint_count = 0;
    TileJob J;
    uint64_t evals = 0;
    for (size_t t = task * kTilesPerTask; t < std::min(tiles, (task + 1) * kTilesPerTask); ++t) {
      const int count = static_cast<int>(std::min<size_t>(kTile, nt - t * kTile));
      loadTile(targets, order.data() + t * kTile, count, use_steps, J);
      evals += relaxTile(S, K, control, J, bound, hints, hint_count);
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

namespace tile {
const Kernels& kernelsForThisCpu() {
  static const Kernels& chosen = [] () -> const Kernels& {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512vl"))
      return kKernelsAvx512;
    if (__builtin_cpu_supports("avx2")) return kKernelsAvx2;
    return kKernelsBaseline;
  }();
  return chosen;
}
}  // namespace tile

}  // namespace roadmap
