#include "roadmap/robot.h"

#include <cmath>
#include <stdexcept>

namespace roadmap {
void validate(const Discretization& disc) {
  if (disc.samples_per_actuator < 2 || disc.samples_per_actuator > 1024)
    throw std::invalid_argument("discretization: samples per actuator must be in [2, 1024]");
  if (!std::isfinite(disc.length_min) || !std::isfinite(disc.length_max) || !(disc.length_min < disc.length_max))
    throw std::invalid_argument("discretization: actuator range must be finite with min < max");
  if (!std::isfinite(disc.cube_size) || !(disc.cube_size >= 1e-4 && disc.cube_size <= 1.0))
    throw std::invalid_argument("discretization: cube size must be in [0.0001, 1] m");
}

}  // namespace roadmap
