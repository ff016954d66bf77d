// One step of the layered relaxation (SPEC 4.5-4.7): for every configuration v of
// the next layer, cost(v) = min over u of the current layer of cost(u) + w(u, v),
// with the predecessor u kept. Exact: the pruned search returns the same costs and
// predecessors as the plain all-pairs loop (ties go to the lowest source index).
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "roadmap/metric.h"
#include "roadmap/thread_pool.h"

namespace roadmap {

using GridSteps = std::array<int8_t, 6>;  // actuator grid indices (j1, j2) of the three sections

inline bool withinSteps(const GridSteps& a, const GridSteps& b, int max_step) {
  for (int k = 0; k < 6; ++k)
    if (std::abs(a[k] - b[k]) > max_step) return false;
  return true;
}

struct LayerPoints {
  std::vector<Feature> features;
  std::vector<GridSteps> steps;  // filled when max_step is used
};

struct RelaxationOutput {
  std::vector<double> cost;    // +inf where no source reaches
  std::vector<int32_t> pred;   // index into the source layer, -1 where cost is +inf
  uint64_t evaluations = 0;    // weight evaluations performed
};

struct RelaxationControl {
  Metric metric = Metric::Angles;
  std::optional<int> max_step;
  ThreadPool* pool = nullptr;  // nullptr: the calling thread only
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();  // checked per block
};

// Branch and bound over a k-d tree of the sources with per-node minimum cost.
// Returns false if the deadline passed (output then incomplete).
bool relaxLayer(const LayerPoints& sources, const std::vector<double>& source_cost, const LayerPoints& targets,
                const RelaxationControl& control, RelaxationOutput& out);

// The plain all-pairs loop: the reference the pruned search must equal.
void relaxLayerAllPairs(const LayerPoints& sources, const std::vector<double>& source_cost,
                        const LayerPoints& targets, const RelaxationControl& control, RelaxationOutput& out);

}  // namespace roadmap
