// A layer's sources prepared for the best-source search of single targets, as the layered
// search needs after a rejected motion: the finite-cost sources in the layer's tile order (k-d
// order, so that runs of kSize are compact), coordinates by dimension, and per run of kSize its
// box and minimum cost. A block whose minimum cost plus the distance from the target to its box
// cannot beat the best so far is skipped. Costs may rise afterwards (update). Weights come from the relaxation's vector
// kernel, so they are bit-identical to edgeWeight's. Immutable once built; best() is thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include "roadmap/relax/layered_relaxation.h"

namespace roadmap {

class SourceBlocks {
 public:
  static constexpr uint32_t kSize = 64;

  // layer.order may be empty (index order). cost: per layer index, +inf for unreachable.
  // feature_dims: the points' dimension, as RelaxationControl::feature_dims (std::invalid_argument
  // unless withFeatureDims takes it).
  SourceBlocks(const LayerPoints& layer, const std::vector<double>& cost, Metric metric, int feature_dims);

  // The minimum of cost(u) + w(u, t) over the sources u not in `excluded` (sorted ascending),
  // ties to the lowest u; +inf and -1 when none. Returns the weights computed.
  uint64_t best(const Feature& t, const std::vector<int32_t>& excluded, double& cost, int32_t& pred) const;

  // The sources of one target in increasing cost(u) + w(u, t), ties to the lowest u, one at a time:
  // blocks are opened in the order of their bounds, only as far as the next source needs. What a
  // search walks when most of a target's motions are refused. Reads the blocks: none may change
  // (update) while it lives.
  class Ordered {
   public:
    Ordered(const SourceBlocks& blocks, const Feature& t);
    // The next source (total = cost(u) + w(u, t)); false when none is left.
    bool next(double& total, int32_t& u);
    uint64_t evaluations() const { return evaluations_; }

   private:
    template <class M>
    void open(uint32_t b);
    const SourceBlocks& blocks_;
    Feature t_;
    std::vector<std::pair<double, uint32_t>> order_;  // (bound, block), ascending
    size_t opened_ = 0;
    std::vector<std::pair<double, int32_t>> heap_;  // min-heap of (total, u)
    uint64_t evaluations_ = 0;
  };

  // Source u's cost has changed to `cost` (the layered search only raises costs; an unreachable
  // source stays unreachable). Not thread-safe against best().
  void update(uint32_t u, double cost);

 private:
  template <class M, int D>
  std::vector<std::pair<double, uint32_t>> blockOrder(const Feature& t) const;
  std::vector<std::pair<double, uint32_t>> blockOrder(const Feature& t) const;  // of the metric and dimension
  template <class M, int D>  // best() with the metric's traits (metric.h) and the dimension: one dispatch per call
  uint64_t bestFor(const Feature& t, const std::vector<int32_t>& excluded, double& cost, int32_t& pred) const;

  Metric metric_;
  int dims_;
  uint32_t n_ = 0, blocks_ = 0;
  std::vector<double> soa_[kMaxFeatureDims], cost_;  // padded for the kernel; the first dims_ filled
  std::vector<int32_t> index_;                       // layer index of each position
  std::vector<int32_t> position_;                    // position of each layer index, -1 if unreachable
  std::vector<double> lo_[kMaxFeatureDims], hi_[kMaxFeatureDims], min_cost_;
};

}  // namespace roadmap
