#include "roadmap/relax/source_blocks.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "relaxation_kernels.h"

namespace roadmap {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

// Bounds and weights round differently by a few ulps: a block is skipped only beyond that.
inline bool beyond(double bound, double best) { return bound - 1e-12 * bound - 1e-15 > best; }
}  // namespace

SourceBlocks::SourceBlocks(const LayerPoints& layer, const std::vector<double>& cost, Metric metric, int feature_dims)
    : metric_(metric), dims_(withFeatureDims(feature_dims, [](auto d) { return decltype(d)::value; })) {
  const size_t size = cost.size();
  position_.assign(size, -1);
  for (size_t p = 0; p < size; ++p) {
    const uint32_t u = layer.order.empty() ? static_cast<uint32_t>(p) : layer.order[p];
    if (cost[u] < kInf) {
      position_[u] = static_cast<int32_t>(index_.size());
      index_.push_back(static_cast<int32_t>(u));
    }
  }
  n_ = static_cast<uint32_t>(index_.size());
  blocks_ = (n_ + kSize - 1) / kSize;
  for (int k = 0; k < dims_; ++k) {
    soa_[k].assign(n_ + kernels::kLane, 0.0);
    lo_[k].assign(blocks_, kInf);
    hi_[k].assign(blocks_, -kInf);
  }
  cost_.assign(n_ + kernels::kLane, kInf);
  min_cost_.assign(blocks_, kInf);
  for (uint32_t i = 0; i < n_; ++i) {
    const uint32_t u = static_cast<uint32_t>(index_[i]), b = i / kSize;
    for (int k = 0; k < dims_; ++k) {
      const double x = layer.features[u].v[k];
      soa_[k][i] = x;
      lo_[k][b] = std::min(lo_[k][b], x);
      hi_[k][b] = std::max(hi_[k][b], x);
    }
    cost_[i] = cost[u];
    min_cost_[b] = std::min(min_cost_[b], cost[u]);
  }
}

void SourceBlocks::update(uint32_t u, double cost) {
  if (position_[u] < 0) return;
  const uint32_t p = static_cast<uint32_t>(position_[u]), b = p / kSize;
  cost_[p] = cost;
  min_cost_[b] = kInf;
  for (uint32_t i = b * kSize; i < std::min(n_, (b + 1) * kSize); ++i) min_cost_[b] = std::min(min_cost_[b], cost_[i]);
}

uint64_t SourceBlocks::best(const Feature& t, const std::vector<int32_t>& excluded, double& cost, int32_t& pred) const {
  return withMetric(metric_, [&](auto m) {
    return withFeatureDims(dims_,
                           [&](auto d) { return bestFor<decltype(m), decltype(d)::value>(t, excluded, cost, pred); });
  });
}

template <class M, int D>
std::vector<std::pair<double, uint32_t>> SourceBlocks::blockOrder(const Feature& t) const {
  std::vector<std::pair<double, uint32_t>> order(blocks_);
  for (uint32_t b = 0; b < blocks_; ++b) {
    double sum = 0;
    for (int k = 0; k < D; ++k) {
      const double g = gapToInterval<M>(k, t.v[k], lo_[k][b], hi_[k][b]);
      sum += g * g;
    }
    order[b] = {min_cost_[b] + std::sqrt(sum), b};
  }
  std::sort(order.begin(), order.end());
  return order;
}

std::vector<std::pair<double, uint32_t>> SourceBlocks::blockOrder(const Feature& t) const {
  return withMetric(metric_, [&](auto m) {
    return withFeatureDims(dims_, [&](auto d) { return blockOrder<decltype(m), decltype(d)::value>(t); });
  });
}

template <class M, int D>
uint64_t SourceBlocks::bestFor(const Feature& t, const std::vector<int32_t>& excluded, double& cost,
                               int32_t& pred) const {
  cost = kInf;
  pred = -1;
  if (n_ == 0) return 0;
  const std::vector<std::pair<double, uint32_t>> order = blockOrder<M, D>(t);
  uint64_t evaluations = 0;
  double w[kSize + kernels::kLane];
  for (const auto& [bound, b] : order) {
    if (beyond(bound, cost)) break;  // in increasing bound: so is every later block
    const uint32_t begin = b * kSize, m = std::min(kSize, n_ - begin);
    const double* soa[D];
    for (int k = 0; k < D; ++k) soa[k] = soa_[k].data() + begin;
    kernels::leafWeights<M>(soa, cost_.data() + begin, m, t.v, w, D);
    evaluations += m;
    for (uint32_t i = 0; i < m; ++i) {
      const int32_t u = index_[begin + i];
      if ((w[i] < cost || (w[i] == cost && u < pred)) && !std::binary_search(excluded.begin(), excluded.end(), u)) {
        cost = w[i];
        pred = u;
      }
    }
  }
  return evaluations;
}

namespace {
// Min-heap order of (total, u): the smallest total, then the lowest u, on top.
bool laterSource(const std::pair<double, int32_t>& x, const std::pair<double, int32_t>& y) { return x > y; }
}  // namespace

SourceBlocks::Ordered::Ordered(const SourceBlocks& blocks, const Feature& t)
    : blocks_(blocks), t_(t), order_(blocks.blockOrder(t)) {}

template <class M>
void SourceBlocks::Ordered::open(uint32_t b) {
  double w[kSize + kernels::kLane];
  const uint32_t begin = b * kSize, m = std::min(kSize, blocks_.n_ - begin);
  const double* soa[kMaxFeatureDims];
  for (int k = 0; k < blocks_.dims_; ++k) soa[k] = blocks_.soa_[k].data() + begin;
  kernels::leafWeights<M>(soa, blocks_.cost_.data() + begin, m, t_.v, w, blocks_.dims_);
  evaluations_ += m;
  for (uint32_t i = 0; i < m; ++i) {
    if (!(w[i] < kInf)) continue;
    heap_.emplace_back(w[i], blocks_.index_[begin + i]);
    std::push_heap(heap_.begin(), heap_.end(), laterSource);
  }
}

bool SourceBlocks::Ordered::next(double& total, int32_t& u) {
  // A block may hold the next source unless its bound is beyond the best total in hand.
  while (opened_ < order_.size() && (heap_.empty() || !beyond(order_[opened_].first, heap_.front().first))) {
    const uint32_t b = order_[opened_++].second;
    withMetric(blocks_.metric_, [&](auto m) { open<decltype(m)>(b); });
  }
  if (heap_.empty()) return false;
  std::pop_heap(heap_.begin(), heap_.end(), laterSource);
  total = heap_.back().first;
  u = heap_.back().second;
  heap_.pop_back();
  return true;
}

}  // namespace roadmap
