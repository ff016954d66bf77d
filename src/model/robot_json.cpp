#include "roadmap/robot_json.h"

#include <cmath>
#include <stdexcept>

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

NamedRobot namedRobotFromJson(const nlohmann::json& j, const NamedRobot& fallback) {
  if (!j.is_object()) throw std::invalid_argument("robot description: must be a JSON object");
  NamedRobot out = fallback;
  nlohmann::json model = nlohmann::json::object();
  for (const auto& [key, value] : j.items()) {
    if (key == "name") {
      if (!value.is_string()) throw std::invalid_argument("robot description: 'name' must be a string");
      out.name = value.get<std::string>();
    } else if (key == "discretization") {
      if (!value.is_object()) throw std::invalid_argument("robot description: 'discretization' must be an object");
      for (const auto& [k, v] : value.items()) {
        const std::string field = "discretization." + k;
        if (k == "samples_per_actuator") {
          if (!v.is_number_integer()) throw std::invalid_argument("robot description: '" + field + "' must be an integer");
          const int64_t n = v.get<int64_t>();
          if (n < 2 || n > 1024) throw std::invalid_argument("robot description: '" + field + "' must be in [2, 1024]");
          out.disc.samples_per_actuator = static_cast<int>(n);
        } else if (k == "length_min") out.disc.length_min = finiteNumber(v, field);
        else if (k == "length_max") out.disc.length_max = finiteNumber(v, field);
        else if (k == "cube_size") out.disc.cube_size = finiteNumber(v, field);
        else throw std::invalid_argument("robot description: unknown field '" + field + "'");
      }
    } else {
      model[key] = value;
    }
  }
  // Fields the file leaves out keep the fallback's values, not the defaults of docs/spec.md 1.
  nlohmann::json merged = robotToJson(fallback.robot);
  for (const auto& [key, value] : model.items()) {
    if (key == "ellipse" && value.is_object()) {
      for (const auto& [k, v] : value.items()) merged["ellipse"][k] = v;
    } else {
      merged[key] = value;
    }
  }
  out.robot = robotFromJson(merged);
  checkRobotName(out.name);
  try {
    validate(out.disc);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("robot description: ") + e.what());
  }
  return out;
}

nlohmann::json namedRobotToJson(const NamedRobot& r) {
  nlohmann::json j = robotToJson(r.robot);
  j["name"] = r.name;
  j["discretization"] = discretizationToJson(r.disc);
  return j;
}

}  // namespace roadmap
