#include "roadmap/robot.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "roadmap/format.h"
#include "store/hash.h"

namespace roadmap {
namespace {

double finiteNumber(const nlohmann::json& j, const std::string& field) {
  if (!j.is_number()) throw std::invalid_argument("robot description: '" + field + "' must be a number");
  double v = j.get<double>();
  if (!std::isfinite(v)) throw std::invalid_argument("robot description: '" + field + "' must be finite");
  return v;
}

}  // namespace

RobotDescription robotFromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("robot description: must be a JSON object");
  RobotDescription robot;
  for (const auto& [key, value] : j.items()) {
    if (key == "L") robot.L = finiteNumber(value, key);
    else if (key == "r") robot.r = finiteNumber(value, key);
    else if (key == "sigma") robot.sigma = finiteNumber(value, key);
    else if (key == "gamma") robot.gamma = finiteNumber(value, key);
    else if (key == "ellipse") {
      if (!value.is_object()) throw std::invalid_argument("robot description: 'ellipse' must be an object");
      for (const auto& [k, v] : value.items()) {
        double x = finiteNumber(v, "ellipse." + k);
        if (k == "a") robot.ellipse.a = x;
        else if (k == "b") robot.ellipse.b = x;
        else if (k == "c") robot.ellipse.c = x;
        else if (k == "d") robot.ellipse.d = x;
        else if (k == "e") robot.ellipse.e = x;
        else if (k == "f") robot.ellipse.f = x;
        else throw std::invalid_argument("robot description: unknown field 'ellipse." + k + "'");
      }
    } else {
      throw std::invalid_argument("robot description: unknown field '" + key + "'");
    }
  }
  if (!(robot.L > 0)) throw std::invalid_argument("robot description: 'L' must be > 0");
  if (!(robot.r > 0)) throw std::invalid_argument("robot description: 'r' must be > 0");
  if (robot.sigma < 0) throw std::invalid_argument("robot description: 'sigma' must be >= 0");
  return robot;
}

nlohmann::json robotToJson(const RobotDescription& robot) {
  const Ellipse& e = robot.ellipse;
  return {{"L", robot.L},
          {"r", robot.r},
          {"sigma", robot.sigma},
          {"gamma", robot.gamma},
          {"ellipse", {{"a", e.a}, {"b", e.b}, {"c", e.c}, {"d", e.d}, {"e", e.e}, {"f", e.f}}}};
}

nlohmann::json discretizationToJson(const Discretization& disc) {
  return {{"samples_per_actuator", disc.samples_per_actuator},
          {"length_min", disc.length_min},
          {"length_max", disc.length_max},
          {"cube_size", disc.cube_size}};
}

void validate(const Discretization& disc) {
  if (disc.samples_per_actuator < 2 || disc.samples_per_actuator > 1024)
    throw std::invalid_argument("discretization: samples per actuator must be in [2, 1024]");
  if (!std::isfinite(disc.length_min) || !std::isfinite(disc.length_max) || !(disc.length_min < disc.length_max))
    throw std::invalid_argument("discretization: actuator range must be finite with min < max");
  if (!std::isfinite(disc.cube_size) || !(disc.cube_size >= 1e-4 && disc.cube_size <= 1.0))
    throw std::invalid_argument("discretization: cube size must be in [0.0001, 1] m");
}

uint64_t fingerprint(const RobotDescription& robot, const Discretization& disc) {
  // Canonical text: every parameter printed with round-trip precision, in a fixed order.
  const Ellipse& e = robot.ellipse;
  const double values[] = {robot.L, robot.r, robot.sigma, robot.gamma, e.a, e.b, e.c, e.d, e.e, e.f,
                           disc.length_min, disc.length_max, disc.cube_size};
  std::string text = "continuum-roadmap;format=" + std::to_string(kFormatVersion) +
                     ";samples=" + std::to_string(disc.samples_per_actuator);
  char buf[40];
  for (double v : values) {
    std::snprintf(buf, sizeof buf, ";%.17g", v);
    text += buf;
  }
  return hashBytes(text.data(), text.size());
}

std::string fingerprintHex(uint64_t fp) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fp));
  return buf;
}

}  // namespace roadmap
