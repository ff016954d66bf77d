// One step of the layered relaxation (docs/spec.md 4.5-4.7): for every configuration v of
// the next layer, cost(v) = min over u of the current layer of cost(u) + w(u, v),
// with the predecessor u kept. Exact: the pruned search returns the same costs and
// predecessors as the plain all-pairs loop (ties go to the lowest source index).
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "roadmap/core/deadline.h"
#include "roadmap/core/grid_steps.h"
#include "roadmap/core/metric.h"
#include "roadmap/util/thread_pool.h"

namespace roadmap {

struct LayerPoints {
  std::vector<Feature> features;
  std::vector<GridSteps> steps;  // filled when max_step is used
  std::vector<uint32_t> order;   // tile order of the points (relaxLayerTiled computes it when empty)
};

struct RelaxationOutput {
  std::vector<double> cost;            // +inf where no source reaches
  std::vector<int32_t> pred;           // index into the source layer, -1 where cost is +inf
  uint64_t evaluations = 0;            // weight evaluations performed
  std::vector<uint32_t> target_order;  // the targets' tile order (relaxLayerTiled), to reuse as sources

  // Every one of `targets` unreached, no evaluation yet (target_order untouched).
  void reset(size_t targets) {
    cost.assign(targets, std::numeric_limits<double>::infinity());
    pred.assign(targets, -1);
    evaluations = 0;
  }
};

struct RelaxationControl {
  Metric metric = Metric::Angles;
  int feature_dims = kFeatureDims;  // 2n for an arm of n sections: the points' coordinates (and steps) beyond are 0
  std::optional<int> max_step;
  ThreadPool* pool = nullptr;  // nullptr: the calling thread only
  Deadline deadline;           // checked per block
};

// Calls f(std::integral_constant<int, D>{}) with D = dims, one of 2, 4, 6, 8, 10 (2n for an arm of n sections):
// the one switch from the value to the compile-time dimension. std::invalid_argument for any other value.
template <class F>
decltype(auto) withFeatureDims(int dims, F&& f) {
  if (dims % 2 != 0 || dims < 2 || dims > kMaxFeatureDims)
    throw std::invalid_argument("feature_dims " + std::to_string(dims) +
                                " is not 2, 4, 6, 8 or 10 (two coordinates per section, 1 to 5 sections)");
  return withSectionCount(dims / 2, [&](auto n) { return f(std::integral_constant<int, 2 * decltype(n)::value>{}); });
}

// Both relaxations throw std::invalid_argument when control.feature_dims is not one withFeatureDims takes.
// Tiles of targets against blocks of sources, vector kernels, box bounds per pair of them.
bool relaxLayerTiled(const LayerPoints& sources, const std::vector<double>& source_cost, const LayerPoints& targets,
                     const RelaxationControl& control, RelaxationOutput& out);

// The plain all-pairs loop: the reference the pruned search must equal. Always returns true
// (it checks no deadline), so that it fits LayerRelaxationFn.
bool relaxLayerAllPairs(const LayerPoints& sources, const std::vector<double>& source_cost, const LayerPoints& targets,
                        const RelaxationControl& control, RelaxationOutput& out);

// Either of the above: returns false if the deadline passed (output then incomplete).
using LayerRelaxationFn = bool (*)(const LayerPoints& sources, const std::vector<double>& source_cost,
                                   const LayerPoints& targets, const RelaxationControl& control, RelaxationOutput& out);

}  // namespace roadmap
