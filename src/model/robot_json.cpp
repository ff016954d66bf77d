#include "roadmap/model/robot_json.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace roadmap {
namespace {

double finiteNumber(const nlohmann::json& j, const std::string& field) {
  if (!j.is_number()) throw std::invalid_argument("robot description: '" + field + "' must be a number");
  double v = j.get<double>();
  if (!std::isfinite(v)) throw std::invalid_argument("robot description: '" + field + "' must be finite");
  return v;
}

// The physical range of each field a description may give (schema/robot.schema.json): beyond it a build
// would only run out of memory or produce nonsense. Metres and radians.
struct Range {
  const char* field;
  double lo, hi;
};
constexpr double kTwoPi = 6.283185307179586;
constexpr Range kRanges[] = {{"L", 0.001, 5},
                             {"r", 0.0001, 1},
                             {"sigma", 0, 5},
                             {"gamma", -kTwoPi, kTwoPi},
                             {"ellipse.a", -1e6, 1e6},
                             {"ellipse.b", -1e6, 1e6},
                             {"ellipse.c", -1e6, 1e6},
                             {"ellipse.d", -1e6, 1e6},
                             {"ellipse.e", -1e6, 1e6},
                             {"ellipse.f", -1e6, 1e6},
                             {"discretization.length_min", -1, 1},
                             {"discretization.length_max", -1, 1}};

void checkRange(const std::string& field, double v) {
  for (const Range& r : kRanges) {
    if (field != r.field || (v >= r.lo && v <= r.hi)) continue;
    std::ostringstream o;
    o << "robot description: '" << field << "' is " << v << ", outside its physical range [" << r.lo << ", " << r.hi
      << "]";
    throw std::invalid_argument(o.str());
  }
}

void checkRanges(const NamedRobot& r) {
  const Ellipse& e = r.robot.ellipse;
  const std::pair<const char*, double> values[] = {{"L", r.robot.L},
                                                   {"r", r.robot.r},
                                                   {"sigma", r.robot.sigma},
                                                   {"gamma", r.robot.gamma},
                                                   {"ellipse.a", e.a},
                                                   {"ellipse.b", e.b},
                                                   {"ellipse.c", e.c},
                                                   {"ellipse.d", e.d},
                                                   {"ellipse.e", e.e},
                                                   {"ellipse.f", e.f},
                                                   {"discretization.length_min", r.disc.length_min},
                                                   {"discretization.length_max", r.disc.length_max}};
  for (const auto& [field, v] : values) checkRange(field, v);
}

}  // namespace

RobotDescription robotFromJson(const nlohmann::json& j) {
  if (!j.is_object()) throw std::invalid_argument("robot description: must be a JSON object");
  RobotDescription robot;
  for (const auto& [key, value] : j.items()) {
    if (key == "L")
      robot.L = finiteNumber(value, key);
    else if (key == "r")
      robot.r = finiteNumber(value, key);
    else if (key == "sigma")
      robot.sigma = finiteNumber(value, key);
    else if (key == "gamma")
      robot.gamma = finiteNumber(value, key);
    else if (key == "ellipse") {
      if (!value.is_object()) throw std::invalid_argument("robot description: 'ellipse' must be an object");
      for (const auto& [k, v] : value.items()) {
        double x = finiteNumber(v, "ellipse." + k);
        if (k == "a")
          robot.ellipse.a = x;
        else if (k == "b")
          robot.ellipse.b = x;
        else if (k == "c")
          robot.ellipse.c = x;
        else if (k == "d")
          robot.ellipse.d = x;
        else if (k == "e")
          robot.ellipse.e = x;
        else if (k == "f")
          robot.ellipse.f = x;
        else
          throw std::invalid_argument("robot description: unknown field 'ellipse." + k + "'");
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
          if (!v.is_number_integer())
            throw std::invalid_argument("robot description: '" + field + "' must be an integer");
          const int64_t n = v.get<int64_t>();
          if (n < 2 || n > 1024) throw std::invalid_argument("robot description: '" + field + "' must be in [2, 1024]");
          out.disc.samples_per_actuator = static_cast<int>(n);
        } else if (k == "length_min")
          out.disc.length_min = finiteNumber(v, field);
        else if (k == "length_max")
          out.disc.length_max = finiteNumber(v, field);
        else if (k == "cube_size")
          out.disc.cube_size = finiteNumber(v, field);
        else
          throw std::invalid_argument("robot description: unknown field '" + field + "'");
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
  checkRanges(out);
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
