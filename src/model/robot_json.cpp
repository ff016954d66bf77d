#include "roadmap/model/robot_json.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace roadmap {
namespace {

[[noreturn]] void refuse(const std::string& what) { throw std::invalid_argument("robot description: " + what); }

double finiteNumber(const nlohmann::json& j, const std::string& field) {
  if (!j.is_number()) refuse("'" + field + "' must be a number");
  double v = j.get<double>();
  if (!std::isfinite(v)) refuse("'" + field + "' must be finite");
  return v;
}

// The physical range of each field a description may give (schema/robot.schema.json): beyond it a build
// would only run out of memory or produce nonsense. Metres and radians.
struct Range {
  const char* field;
  double lo, hi;
};
constexpr double kTwoPi = 6.283185307179586;
constexpr Range kRanges[] = {
    {"L", 0.001, 5},          {"r", 0.0001, 1},         {"sigma", 0, 5},          {"gamma", -kTwoPi, kTwoPi},
    {"ellipse.a", -1e6, 1e6}, {"ellipse.b", -1e6, 1e6}, {"ellipse.c", -1e6, 1e6}, {"ellipse.d", -1e6, 1e6},
    {"ellipse.e", -1e6, 1e6}, {"ellipse.f", -1e6, 1e6}, {"length_min", -1, 1},    {"length_max", -1, 1}};

// `key` is the field's entry in kRanges, `shown` its name in the description.
void checkRange(const std::string& shown, const std::string& key, double v) {
  for (const Range& r : kRanges) {
    if (key != r.field || (v >= r.lo && v <= r.hi)) continue;
    std::ostringstream o;
    o << "'" << shown << "' is " << v << ", outside its physical range [" << r.lo << ", " << r.hi << "]";
    refuse(o.str());
  }
}

// "" for the legacy form's top-level fields, "sections[i]." in the sectioned form.
std::string sectionPrefix(bool sectioned, int i) { return sectioned ? "sections[" + std::to_string(i) + "]." : ""; }

void checkGeometry(const SectionGeometry& s, const std::string& prefix) {
  const Ellipse& e = s.ellipse;
  const std::pair<const char*, double> values[] = {
      {"L", s.L},         {"r", s.r},         {"sigma", s.sigma}, {"gamma", s.gamma}, {"ellipse.a", e.a},
      {"ellipse.b", e.b}, {"ellipse.c", e.c}, {"ellipse.d", e.d}, {"ellipse.e", e.e}, {"ellipse.f", e.f}};
  if (!(s.L > 0)) refuse("'" + prefix + "L' must be > 0");
  if (!(s.r > 0)) refuse("'" + prefix + "r' must be > 0");
  if (s.sigma < 0) refuse("'" + prefix + "sigma' must be >= 0");
  for (const auto& [field, v] : values) checkRange(prefix + field, field, v);
}

// Overwrites the fields `j` gives; `prefix` names them in errors.
void readGeometry(const nlohmann::json& j, const std::string& prefix, SectionGeometry& s) {
  if (!j.is_object())
    refuse("'" + (prefix.empty() ? std::string("robot") : prefix.substr(0, prefix.size() - 1)) + "' must be an object");
  for (const auto& [key, value] : j.items()) {
    const std::string field = prefix + key;
    if (key == "L")
      s.L = finiteNumber(value, field);
    else if (key == "r")
      s.r = finiteNumber(value, field);
    else if (key == "sigma")
      s.sigma = finiteNumber(value, field);
    else if (key == "gamma")
      s.gamma = finiteNumber(value, field);
    else if (key == "ellipse") {
      if (!value.is_object()) refuse("'" + field + "' must be an object");
      double* slots[] = {&s.ellipse.a, &s.ellipse.b, &s.ellipse.c, &s.ellipse.d, &s.ellipse.e, &s.ellipse.f};
      for (const auto& [k, v] : value.items()) {
        if (k.size() != 1 || k[0] < 'a' || k[0] > 'f') refuse("unknown field '" + field + "." + k + "'");
        *slots[k[0] - 'a'] = finiteNumber(v, field + "." + k);
      }
    } else {
      refuse("unknown field '" + field + "'");
    }
  }
}

// The robot part of `j` over `base` (whose sections supply what a section leaves out).
RobotDescription readRobot(const nlohmann::json& j, const RobotDescription& base) {
  if (!j.is_object()) refuse("must be a JSON object");
  RobotDescription robot = base;
  if (!j.contains("sections")) {
    SectionGeometry s = base.sections.empty() ? SectionGeometry{} : base.sections[0];
    readGeometry(j, "", s);
    robot.sections = PerSection<SectionGeometry>(3, s);
    checkGeometry(s, "");
    return robot;
  }
  for (const auto& [key, value] : j.items())
    if (key != "sections") refuse("'" + key + "' cannot be given beside 'sections': give it in each section");
  const nlohmann::json& list = j["sections"];
  if (!list.is_array() || list.empty() || list.size() > static_cast<size_t>(kMaxSections))
    refuse("'sections' must be an array of 1 to " + std::to_string(kMaxSections) + " sections, from the base");
  robot.sections = PerSection<SectionGeometry>();
  for (size_t i = 0; i < list.size(); ++i) {
    SectionGeometry s =
        base.sections.empty() ? SectionGeometry{} : base.sections[std::min<int>(i, base.sections.size() - 1)];
    readGeometry(list[i], sectionPrefix(true, i), s);
    checkGeometry(s, sectionPrefix(true, i));
    robot.sections.push_back(s);
  }
  return robot;
}

// One discretization field: a scalar for every section or an array of one value a section.
template <class T, class Read>
void readPerSection(const nlohmann::json& v, const std::string& field, int sections, Read read,
                    PerSection<SectionSampling>& out, T SectionSampling::*member) {
  if (!v.is_array()) {
    const T x = read(v, field);
    for (SectionSampling& s : out) s.*member = x;
    return;
  }
  if (v.size() != static_cast<size_t>(sections))
    refuse("'" + field + "' has " + std::to_string(v.size()) + " entries for an arm of " + std::to_string(sections) +
           " sections");
  for (int i = 0; i < sections; ++i) out[i].*member = read(v[i], field + "[" + std::to_string(i) + "]");
}

int samplesPerActuator(const nlohmann::json& v, const std::string& field) {
  if (!v.is_number_integer()) refuse("'" + field + "' must be an integer");
  const int64_t n = v.get<int64_t>();
  if (n < 2 || n > 1024) refuse("'" + field + "' must be in [2, 1024]");
  return static_cast<int>(n);
}

double lengthMin(const nlohmann::json& v, const std::string& field) {
  const double x = finiteNumber(v, field);
  checkRange(field, "length_min", x);
  return x;
}
double lengthMax(const nlohmann::json& v, const std::string& field) {
  const double x = finiteNumber(v, field);
  checkRange(field, "length_max", x);
  return x;
}

Discretization readDiscretization(const nlohmann::json& j, const Discretization& base, int sections) {
  Discretization disc = base;
  disc.sections = PerSection<SectionSampling>();
  for (int i = 0; i < sections; ++i)
    disc.sections.push_back(base.sections.empty() ? SectionSampling{}
                                                  : base.sections[std::min(i, base.sections.size() - 1)]);
  if (j.is_null()) return disc;
  if (!j.is_object()) refuse("'discretization' must be an object");
  for (const auto& [k, v] : j.items()) {
    const std::string field = "discretization." + k;
    if (k == "samples_per_actuator")
      readPerSection(v, field, sections, samplesPerActuator, disc.sections, &SectionSampling::samples_per_actuator);
    else if (k == "length_min")
      readPerSection(v, field, sections, lengthMin, disc.sections, &SectionSampling::length_min);
    else if (k == "length_max")
      readPerSection(v, field, sections, lengthMax, disc.sections, &SectionSampling::length_max);
    else if (k == "cube_size")
      disc.cube_size = finiteNumber(v, field);
    else
      refuse("unknown field '" + field + "'");
  }
  return disc;
}

nlohmann::json geometryToJson(const SectionGeometry& s) {
  const Ellipse& e = s.ellipse;
  return {{"L", s.L},
          {"r", s.r},
          {"sigma", s.sigma},
          {"gamma", s.gamma},
          {"ellipse", {{"a", e.a}, {"b", e.b}, {"c", e.c}, {"d", e.d}, {"e", e.e}, {"f", e.f}}}};
}

template <class T>
nlohmann::json perSectionToJson(const Discretization& disc, T SectionSampling::*member) {
  nlohmann::json list = nlohmann::json::array();
  bool alike = true;
  for (const SectionSampling& s : disc.sections) {
    list.push_back(s.*member);
    alike = alike && s.*member == disc.sections[0].*member;
  }
  return alike && !disc.sections.empty() ? list[0] : list;
}

bool identicalSections(const RobotDescription& robot) {
  for (const SectionGeometry& s : robot.sections)
    if (!(s == robot.sections[0])) return false;
  return true;
}

// Valid samples of each section's grid, multiplied: the configurations a build would enumerate.
long double configurations(const RobotDescription& robot, const Discretization& disc) {
  long double total = 1;
  for (int i = 0; i < robot.sectionCount(); ++i) {
    const SectionSampling& d = disc.sections[i];
    const int n = d.samples_per_actuator;
    int valid = 0;
    for (int j1 = 0; j1 < n; ++j1)
      for (int j2 = 0; j2 < n; ++j2) {
        const double l1 = sampleLength(d, j1), l2 = sampleLength(d, j2);
        valid += robot.sections[i].ellipse(l1, l2) >= 0.0;
      }
    total *= valid;
  }
  return total;
}

// Ids are 32 bits: refuse a discretization with more configurations, and say what cap on every
// section's samples per actuator would fit.
void checkIdSpace(const NamedRobot& r) {
  constexpr long double kIds = 4294967296.0L;
  const long double count = configurations(r.robot, r.disc);
  if (count < kIds) return;
  int best = 0;
  for (int lo = 2, hi = 1024; lo <= hi;) {
    const int cap = lo + (hi - lo) / 2;
    Discretization d = r.disc;
    for (SectionSampling& s : d.sections) s.samples_per_actuator = std::min(s.samples_per_actuator, cap);
    if (configurations(r.robot, d) < kIds)
      best = cap, lo = cap + 1;
    else
      hi = cap - 1;
  }
  std::ostringstream o;
  o << "'discretization.samples_per_actuator' gives " << static_cast<double>(count)
    << " configurations, more than the 2^32 a configuration id can number";
  if (best) o << "; at most " << best << " samples per actuator in every section would fit";
  refuse(o.str());
}

}  // namespace

RobotDescription robotFromJson(const nlohmann::json& j) { return readRobot(j, RobotDescription{}); }

nlohmann::json robotToJson(const RobotDescription& robot) {
  if (robot.sectionCount() == 3 && identicalSections(robot)) return geometryToJson(robot.sections[0]);
  nlohmann::json list = nlohmann::json::array();
  for (const SectionGeometry& s : robot.sections) list.push_back(geometryToJson(s));
  return {{"sections", list}};
}

nlohmann::json discretizationToJson(const Discretization& disc) {
  return {{"samples_per_actuator", perSectionToJson(disc, &SectionSampling::samples_per_actuator)},
          {"length_min", perSectionToJson(disc, &SectionSampling::length_min)},
          {"length_max", perSectionToJson(disc, &SectionSampling::length_max)},
          {"cube_size", disc.cube_size}};
}

NamedRobot namedRobotFromJson(const nlohmann::json& j, const NamedRobot& fallback) {
  if (!j.is_object()) refuse("must be a JSON object");
  NamedRobot out = fallback;
  nlohmann::json model = nlohmann::json::object(), disc;
  for (const auto& [key, value] : j.items()) {
    if (key == "name") {
      if (!value.is_string()) refuse("'name' must be a string");
      out.name = value.get<std::string>();
    } else if (key == "discretization") {
      disc = value;
    } else {
      model[key] = value;
    }
  }
  // Fields the file leaves out keep the fallback's values, not the defaults of docs/spec.md 1.
  out.robot = readRobot(model, fallback.robot);
  out.disc = readDiscretization(disc, fallback.disc, out.robot.sectionCount());
  checkRobotName(out.name);
  try {
    validate(out.disc, out.robot.sectionCount());
  } catch (const std::invalid_argument& e) {
    refuse(e.what());
  }
  checkIdSpace(out);
  return out;
}

Discretization discretizationFromJson(const nlohmann::json& j, int sections, const Discretization& fallback) {
  return readDiscretization(j, fallback, sections);
}

nlohmann::json namedRobotToJson(const NamedRobot& r) {
  nlohmann::json j = robotToJson(r.robot);
  j["name"] = r.name;
  j["discretization"] = discretizationToJson(r.disc);
  return j;
}

}  // namespace roadmap
