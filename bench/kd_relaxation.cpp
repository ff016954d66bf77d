#include "kd_relaxation.h"

#include "relaxation_kernels.h"

#include <algorithm>
#include <numeric>

namespace roadmap {

namespace {

// Leaves are evaluated by a vector kernel: a bigger leaf costs less than more traversal.
constexpr uint32_t kLeafSize = 24;
using kernels::kLane;
constexpr int kGroup = 8;  // targets per group sharing one traversal

// Squared distances from a leaf's box to each target of a group (coordinates by
// dimension, kGroup targets each), vectorized across the targets.
template <class M, int D>
__attribute__((target_clones("avx2", "default"))) void boxGaps(const double* lo, const double* hi,
                                                               const double (*t)[kGroup], double* out) {
  for (int g = 0; g < kGroup; ++g) out[g] = 0;
  for (int k = 0; k < D; ++k)
    for (int g = 0; g < kGroup; ++g) {
      double gap = gapToInterval<M>(k, t[k][g], lo[k], hi[k]);
      out[g] += gap * gap;
    }
}
constexpr size_t kTargetsPerTask = 64;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Templates over the feature dimension D (the first D coordinates and grid indices are used).
template <int D>
struct Node {
  double lo[D], hi[D];
  double min_cost;
  int8_t jlo[D], jhi[D];
  uint32_t begin, end;
  int32_t left = -1, right = -1;
};

// The sources with finite cost, reordered into a k-d tree.
template <int D>
struct SourceTree {
  std::vector<Node<D>> nodes;
  std::vector<Feature> f;
  std::vector<double> c;
  std::vector<int32_t> orig;
  std::vector<GridSteps> steps;
  bool use_steps = false;
  std::vector<double> soa[D];  // f in tree order, one array per coordinate, for the leaf kernels

  // Builds the nodes over the points in their current order; returns the points in tree order.
  std::vector<uint32_t> buildIndex() {
    std::vector<uint32_t> idx(f.size());
    std::iota(idx.begin(), idx.end(), 0u);
    nodes.reserve(2 * f.size() / kLeafSize + 2);
    buildNode(idx, 0, static_cast<uint32_t>(idx.size()));
    return idx;
  }

  // Builds the tree and stores the points in tree order, padded for the leaf kernels.
  void build() {
    const size_t n = f.size();
    const std::vector<uint32_t> idx = buildIndex();
    auto gather = [&](auto& v) {
      auto copy = v;
      for (size_t i = 0; i < idx.size(); ++i) v[i] = copy[idx[i]];
    };
    gather(f);
    gather(c);
    gather(orig);
    if (use_steps) gather(steps);
    for (int k = 0; k < D; ++k) {
      soa[k].assign(n + kLane, 0.0);
      for (size_t i = 0; i < n; ++i) soa[k][i] = f[i].v[k];
    }
    c.resize(n + kLane, 0.0);  // the kernels read a run past the last point
  }

  int32_t buildNode(std::vector<uint32_t>& idx, uint32_t b, uint32_t e) {
    Node<D> n;
    n.begin = b;
    n.end = e;
    n.min_cost = kInf;
    for (int k = 0; k < D; ++k) {
      n.lo[k] = kInf;
      n.hi[k] = -kInf;
      n.jlo[k] = 127;
      n.jhi[k] = -128;
    }
    for (uint32_t i = b; i < e; ++i) {
      uint32_t p = idx[i];
      n.min_cost = std::min(n.min_cost, c[p]);
      for (int k = 0; k < D; ++k) {
        n.lo[k] = std::min(n.lo[k], f[p].v[k]);
        n.hi[k] = std::max(n.hi[k], f[p].v[k]);
        if (use_steps) {
          n.jlo[k] = std::min(n.jlo[k], steps[p][k]);
          n.jhi[k] = std::max(n.jhi[k], steps[p][k]);
        }
      }
    }
    int32_t id = static_cast<int32_t>(nodes.size());
    nodes.push_back(n);
    if (e - b <= kLeafSize) return id;
    int dim = 0;
    for (int k = 1; k < D; ++k)
      if (n.hi[k] - n.lo[k] > n.hi[dim] - n.lo[dim]) dim = k;
    if (n.hi[dim] == n.lo[dim]) return id;  // all points equal: a leaf
    uint32_t mid = b + (e - b) / 2;
    std::nth_element(idx.begin() + b, idx.begin() + mid, idx.begin() + e, [&](uint32_t x, uint32_t y) {
      return f[x].v[dim] < f[y].v[dim] || (f[x].v[dim] == f[y].v[dim] && x < y);
    });
    int32_t left = buildNode(idx, b, mid);
    int32_t right = buildNode(idx, mid, e);
    nodes[id].left = left;
    nodes[id].right = right;
    return id;
  }
};

// Lower bound of cost(u) + w(u, t) over the node: its minimum cost plus the distance
// from t to its bounding box (periodic coordinates either way round). Branch-free.
template <class M, int D>
inline double lowerBound(const Node<D>& n, const Feature& t) {
  double sum = 0;
  for (int k = 0; k < D; ++k) {
    double g = gapToInterval<M>(k, t.v[k], n.lo[k], n.hi[k]);
    sum += g * g;
  }
  return n.min_cost + std::sqrt(sum);
}

template <int D>
inline bool outsideSteps(const Node<D>& n, const GridSteps& ts, int max_step) {
  for (int k = 0; k < D; ++k)
    if (n.jlo[k] - ts[k] > max_step || ts[k] - n.jhi[k] > max_step) return true;
  return false;
}

template <class M, int D>
inline double lowerBound(const Node<D>& n, const Feature& t, const GridSteps* ts, int max_step) {
  if (ts && outsideSteps(n, *ts, max_step)) return kInf;
  return lowerBound<M>(n, t);
}

// Rounding in the bound and in the weights differs by a few ulps: prune only beyond that.
inline bool beyond(double bound, double best) { return bound - 1e-12 * bound - 1e-15 > best; }

// Depth-first traversal stack: the tree is balanced, so its depth is below 64 for 2^32
// points and the stack holds at most one sibling per level plus the node being expanded.
struct StackItem {
  int32_t node;
  double bound;
};
constexpr int kStackDepth = 128;

// Nearer child on top, so it is expanded first.
template <int D>
inline void pushChildren(StackItem* stack, int& top, const Node<D>& n, double bl, double br) {
  if (bl <= br) {
    stack[top++] = {n.right, br};
    stack[top++] = {n.left, bl};
  } else {
    stack[top++] = {n.left, bl};
    stack[top++] = {n.right, br};
  }
}

struct Best {
  double cost = kInf;
  int32_t pos = -1, orig = std::numeric_limits<int32_t>::max();
};

template <class M, int D>
inline void consider(const SourceTree<D>& T, uint32_t i, const Feature& t, Best& best, uint64_t& evals) {
  double w = T.c[i] + edgeWeight<M>(T.f[i], t);
  ++evals;
  if (w < best.cost || (w == best.cost && T.orig[i] < best.orig)) {
    best.cost = w;
    best.pos = static_cast<int32_t>(i);
    best.orig = T.orig[i];
  }
}

template <class M, int D>
inline void considerLeaf(const SourceTree<D>& T, const Node<D>& n, const Feature& t, Best& best, uint64_t& evals) {
  constexpr uint32_t kBlock = 64;
  double w[kBlock + kLane];
  for (uint32_t b = n.begin; b < n.end; b += kBlock) {
    uint32_t m = std::min(kBlock, n.end - b);
    const double* soa[D];
    for (int k = 0; k < D; ++k) soa[k] = T.soa[k].data() + b;
    kernels::leafWeights<M>(soa, T.c.data() + b, m, t.v, w, D);
    evals += m;
    for (uint32_t i = 0; i < m; ++i)
      if (w[i] < best.cost || (w[i] == best.cost && T.orig[b + i] < best.orig)) {
        best.cost = w[i];
        best.pos = static_cast<int32_t>(b + i);
        best.orig = T.orig[b + i];
      }
  }
}

template <class M, int D>
void query(const SourceTree<D>& T, const Feature& t, const GridSteps* ts, int max_step, int32_t hint, Best& best,
           uint64_t& evals) {
  if (hint >= 0 && (!ts || withinSteps(T.steps[hint], *ts, max_step))) consider<M>(T, hint, t, best, evals);
  StackItem stack[kStackDepth];
  int top = 0;
  stack[top++] = {0, lowerBound<M>(T.nodes[0], t, ts, max_step)};
  while (top > 0) {
    StackItem it = stack[--top];
    if (beyond(it.bound, best.cost) || it.bound == kInf) continue;
    const Node<D>& n = T.nodes[it.node];
    if (n.left < 0) {
      if (!ts) {
        considerLeaf<M>(T, n, t, best, evals);
        continue;
      }
      for (uint32_t i = n.begin; i < n.end; ++i)
        if (withinSteps(T.steps[i], *ts, max_step)) consider<M>(T, i, t, best, evals);
      continue;
    }
    pushChildren(stack, top, n, lowerBound<M>(T.nodes[n.left], t, ts, max_step),
                 lowerBound<M>(T.nodes[n.right], t, ts, max_step));
  }
}

// A group of kGroup targets close in feature space shares one traversal: a node is
// opened when its bound against the group's bounding box may beat the group's worst
// best, and each target is then bounded on its own at the leaves.

template <int D>
struct TargetBox {
  double lo[D], hi[D];
};

template <class M, int D>
inline double groupLowerBound(const Node<D>& n, const TargetBox<D>& g) {
  double sum = 0;
  for (int k = 0; k < D; ++k) {
    double d = gapBetweenIntervals<M>(k, n.lo[k], n.hi[k], g.lo[k], g.hi[k]);
    sum += d * d;
  }
  return n.min_cost + std::sqrt(sum);
}

// sqrt(gap2) > best - min_cost, with the same rounding margin as beyond(), without a sqrt.
inline bool leafBeyond(double gap2, double min_cost, double best) {
  double r = best - min_cost + 1e-12 * (std::abs(best) + 1.0);
  return r < 0 || gap2 > r * r;
}

template <class M, int D>
void queryGroup(const SourceTree<D>& T, const Feature* const* t, int count, const int32_t* hints, int hint_count,
                Best* best, uint64_t& evals) {
  double tsoa[D][kGroup];
  for (int k = 0; k < D; ++k)
    for (int g = 0; g < kGroup; ++g) tsoa[k][g] = (g < count ? t[g] : t[0])->v[k];
  TargetBox<D> box;
  for (int k = 0; k < D; ++k) {
    box.lo[k] = kInf;
    box.hi[k] = -kInf;
    for (int g = 0; g < count; ++g) {
      box.lo[k] = std::min(box.lo[k], t[g]->v[k]);
      box.hi[k] = std::max(box.hi[k], t[g]->v[k]);
    }
  }
  for (int g = 0; g < count; ++g)
    for (int h = 0; h < hint_count; ++h) consider<M>(T, static_cast<uint32_t>(hints[h]), *t[g], best[g], evals);
  auto worst = [&] {
    double w = -kInf;
    for (int g = 0; g < count; ++g) w = std::max(w, best[g].cost);
    return w;
  };
  StackItem stack[kStackDepth];
  int top = 0;
  stack[top++] = {0, groupLowerBound<M>(T.nodes[0], box)};
  double upper = worst();
  while (top > 0) {
    StackItem it = stack[--top];
    if (beyond(it.bound, upper)) continue;
    const Node<D>& n = T.nodes[it.node];
    if (n.left < 0) {
      double gap2[kGroup];
      boxGaps<M, D>(n.lo, n.hi, tsoa, gap2);
      for (int g = 0; g < count; ++g)
        if (!leafBeyond(gap2[g], n.min_cost, best[g].cost)) considerLeaf<M>(T, n, *t[g], best[g], evals);
      upper = worst();
      continue;
    }
    pushChildren(stack, top, n, groupLowerBound<M>(T.nodes[n.left], box), groupLowerBound<M>(T.nodes[n.right], box));
  }
}

// The sources with finite cost, in a tree.
template <int D>
SourceTree<D> sourceTree(const LayerPoints& sources, const std::vector<double>& source_cost, bool use_steps) {
  SourceTree<D> T;
  T.use_steps = use_steps;
  for (size_t s = 0; s < source_cost.size(); ++s) {
    if (!(source_cost[s] < kInf)) continue;
    T.f.push_back(sources.features[s]);
    T.c.push_back(source_cost[s]);
    T.orig.push_back(static_cast<int32_t>(s));
    if (use_steps) T.steps.push_back(sources.steps[s]);
  }
  if (!T.f.empty()) T.build();
  return T;
}

// Targets in k-d order, so that consecutive targets are close and each one's best source
// is a tight first bound for the next.
template <int D>
std::vector<uint32_t> targetOrder(const LayerPoints& targets) {
  SourceTree<D> O;
  O.f = targets.features;
  O.c.assign(targets.features.size(), 0.0);
  return O.buildIndex();
}

// Targets order[begin, end) in groups of kGroup sharing one traversal; each group's best
// sources are the next group's first candidates.
template <int D>
void relaxGroups(const SourceTree<D>& T, const LayerPoints& targets, const std::vector<uint32_t>& order, size_t begin,
                 size_t end, Metric metric, RelaxationOutput& out, uint64_t& evals) {
  int32_t hints[kGroup];
  int hint_count = 0;
  for (size_t k = begin; k < end; k += kGroup) {
    int count = static_cast<int>(std::min<size_t>(kGroup, end - k));
    const Feature* t[kGroup] = {};
    Best best[kGroup];
    for (int g = 0; g < count; ++g) t[g] = &targets.features[order[k + g]];
    withMetric(metric, [&](auto m) { queryGroup<decltype(m), D>(T, t, count, hints, hint_count, best, evals); });
    hint_count = 0;
    for (int g = 0; g < count; ++g) {
      const size_t v = order[k + g];
      out.cost[v] = best[g].cost;
      out.pred[v] = best[g].orig;
      if (std::find(hints, hints + hint_count, best[g].pos) == hints + hint_count) hints[hint_count++] = best[g].pos;
    }
  }
}

// Targets order[begin, end) one by one under max_step.
template <int D>
void relaxWithSteps(const SourceTree<D>& T, const LayerPoints& targets, const std::vector<uint32_t>& order,
                    size_t begin, size_t end, Metric metric, int max_step, RelaxationOutput& out, uint64_t& evals) {
  int32_t hint = -1;  // the previous target's best: a real candidate, so exactness is kept
  for (size_t k = begin; k < end; ++k) {
    const size_t v = order[k];
    Best best;
    const GridSteps* ts = &targets.steps[v];
    withMetric(metric, [&](auto m) { query<decltype(m), D>(T, targets.features[v], ts, max_step, hint, best, evals); });
    if (best.pos >= 0) {
      out.cost[v] = best.cost;
      out.pred[v] = best.orig;
      hint = best.pos;
    }
  }
}

template <int D>
bool relaxLayerOfDims(const LayerPoints& sources, const std::vector<double>& source_cost, const LayerPoints& targets,
                      const RelaxationControl& control, RelaxationOutput& out) {
  const size_t nt = targets.features.size();
  out.reset(nt);
  const SourceTree<D> T = sourceTree<D>(sources, source_cost, control.max_step.has_value());
  if (T.f.empty() || nt == 0) return true;
  const std::vector<uint32_t> order = targetOrder<D>(targets);
  std::atomic<uint64_t> evaluations{0};
  std::atomic<bool> cancelled{false};
  runTasks(control.pool, (nt + kTargetsPerTask - 1) / kTargetsPerTask, [&](size_t task) {
    if (cancelled.load(std::memory_order_relaxed)) return;
    if (control.deadline.expired()) {
      cancelled = true;
      return;
    }
    uint64_t evals = 0;
    const size_t begin = task * kTargetsPerTask, end = std::min(nt, begin + kTargetsPerTask);
    if (control.max_step)
      relaxWithSteps(T, targets, order, begin, end, control.metric, *control.max_step, out, evals);
    else
      relaxGroups(T, targets, order, begin, end, control.metric, out, evals);
    evaluations += evals;
  });
  out.evaluations = evaluations.load();
  return !cancelled.load();
}

}  // namespace

bool relaxLayer(const LayerPoints& sources, const std::vector<double>& source_cost, const LayerPoints& targets,
                const RelaxationControl& control, RelaxationOutput& out) {
  return withFeatureDims(control.feature_dims, [&](auto d) {
    return relaxLayerOfDims<decltype(d)::value>(sources, source_cost, targets, control, out);
  });
}

}  // namespace roadmap
