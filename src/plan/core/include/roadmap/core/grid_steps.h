// A roadmap configuration's position on the actuator grid: the indices (j1, j2) of each
// section's sample (docs/spec.md 2), as the max_step option compares them.
#pragma once

#include <array>
#include <cstdint>
#include <cstdlib>

#include "roadmap/core/metric.h"

namespace roadmap {

// (j1, j2) of each section from the base; 0 beyond the arm's sections.
using GridSteps = std::array<int8_t, kMaxFeatureDims>;

inline bool withinSteps(const GridSteps& a, const GridSteps& b, int max_step) {
  for (int k = 0; k < kMaxFeatureDims; ++k)
    if (std::abs(a[k] - b[k]) > max_step) return false;
  return true;
}

}  // namespace roadmap
