// What a sensor decoder refuses: the input field that is wrong, and whether the input is too large
// (a limit) or malformed.
#pragma once

#include <stdexcept>
#include <string>

namespace roadmap::sensors {

struct SensorError : std::runtime_error {
  enum class Kind { Invalid, TooLarge };
  SensorError(Kind k, std::string f, const std::string& message)
      : std::runtime_error(message), kind(k), field(std::move(f)) {}
  Kind kind;
  std::string field;  // e.g. "fx", "data", "POINTS"
};

}  // namespace roadmap::sensors
