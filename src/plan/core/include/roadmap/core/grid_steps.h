// A roadmap configuration's position on the actuator grid: the indices (j1, j2) of each
// section's sample (docs/spec.md 2), as the max_step option compares them.
#pragma once

#include <array>
#include <cstdint>
#include <cstdlib>

namespace roadmap {

using GridSteps = std::array<int8_t, 6>;  // (j1, j2) of sections 1, 2, 3

inline bool withinSteps(const GridSteps& a, const GridSteps& b, int max_step) {
  for (int k = 0; k < 6; ++k)
    if (std::abs(a[k] - b[k]) > max_step) return false;
  return true;
}

}  // namespace roadmap
