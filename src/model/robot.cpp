#include "roadmap/model/robot.h"

#include <cmath>
#include <stdexcept>

namespace roadmap {

bool isValidRobotName(const std::string& name) {
  if (name.empty() || name.size() > kMaxRobotNameLength) return false;
  auto lowerOrDigit = [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'); };
  if (!lowerOrDigit(name[0])) return false;
  for (char c : name)
    if (!lowerOrDigit(c) && c != '_' && c != '-') return false;
  return true;
}

void checkRobotName(const std::string& name) {
  if (isValidRobotName(name)) return;
  bool printable = name.size() <= 2 * kMaxRobotNameLength;
  for (char c : name) printable = printable && c >= 0x20 && c < 0x7f && c != '"' && c != '\\';
  const std::string which =
      printable ? "robot name \"" + name + "\"" : "robot name of " + std::to_string(name.size()) + " bytes";
  throw std::invalid_argument(which +
                              " is not valid: it must be 1-64 characters of a-z, 0-9, '_' and '-', "
                              "starting with a letter or digit");
}

void validate(const Discretization& disc) {
  if (disc.samples_per_actuator < 2 || disc.samples_per_actuator > 1024)
    throw std::invalid_argument("discretization: samples per actuator must be in [2, 1024]");
  if (!std::isfinite(disc.length_min) || !std::isfinite(disc.length_max) || !(disc.length_min < disc.length_max))
    throw std::invalid_argument("discretization: actuator range must be finite with min < max");
  if (!std::isfinite(disc.cube_size) || !(disc.cube_size >= 1e-4 && disc.cube_size <= 1.0))
    throw std::invalid_argument("discretization: cube size must be in [0.0001, 1] m");
}

}  // namespace roadmap
