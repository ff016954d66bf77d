#include "roadmap/api/request.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "request_fields.h"
#include "roadmap/api/scene_store.h"
#include "roadmap/api/trajectory_json.h"

namespace roadmap {

using nlohmann::json;

namespace {

uint32_t parseId(const json& j, const std::string& path, const Roadmap& rm) {
  int64_t v = integerNumber(j, path, 0, std::numeric_limits<int64_t>::max());
  if (static_cast<uint64_t>(v) >= rm.configurationCount())
    invalid(ErrorCode::UnknownConfiguration, path + " " + std::to_string(v) +
                                                 " is not a configuration of this roadmap (ids are 0 to " +
                                                 std::to_string(rm.configurationCount() - 1) + ")");
  return static_cast<uint32_t>(v);
}

// Section i of "lengths": its nearest sample ordinal; adds the squared snap distance to total2 and
// sets *exact to the lengths as given when they lie inside the actuator range and the section's ellipse.
int parseSectionLengths(const json& sec, int i, const std::string& sp, const Roadmap& rm, double& total2,
                        std::optional<SectionLengths>* exact) {
  const SectionSampling& disc = rm.record().disc.sections[i];
  const double step = (disc.length_max - disc.length_min) / (disc.samples_per_actuator - 1);
  if (!sec.is_array() || (sec.size() != 2 && sec.size() != 3)) invalid(sp + " must be [l1, l2] or [l1, l2, l3]");
  double l1 = finiteNumber(sec[0], sp + "[0]", -1.0, 1.0), l2 = finiteNumber(sec[1], sp + "[1]", -1.0, 1.0);
  if (sec.size() == 3) {
    double l3 = finiteNumber(sec[2], sp + "[2]", -1.0, 1.0);
    if (std::abs(l1 + l2 + l3) > 1e-9)
      invalid(ErrorCode::ConfigurationNotOnRobot, sp + ": l3 must equal -(l1 + l2) (inextensible backbone)");
  }
  double dist = 0;
  int ordinal = rm.samples().section(i).nearest(l1, l2, &dist);
  if (dist > 1.5 * step)
    invalid(ErrorCode::ConfigurationNotOnRobot, sp + " lies " + json(dist).dump() +
                                                    " m from the nearest valid sample: outside the actuator range "
                                                    "or the valid ellipse");
  total2 += dist * dist;
  // What ValidityChecker::withinActuatorLimits asks of a section.
  const bool inside = l1 >= disc.length_min && l1 <= disc.length_max && l2 >= disc.length_min &&
                      l2 <= disc.length_max && rm.robot().sections[i].ellipse(l1, l2) >= 0.0;
  if (inside) *exact = SectionLengths{l1, l2};
  return ordinal;
}

ConfigSpec parseLengths(const json& lengths, const std::string& lp, const Roadmap& rm) {
  const int n = rm.robot().sectionCount();
  if (!lengths.is_array() || lengths.size() != static_cast<size_t>(n))
    invalid(lp + " must be an array of " + std::to_string(n) + (n == 1 ? " section" : " sections"));
  SectionOrdinals o;
  double total2 = 0;
  ArmLengths given(n);
  bool all_inside = true;
  for (int i = 0; i < n; ++i) {
    std::optional<SectionLengths> exact;
    o.s[i] = parseSectionLengths(lengths[i], i, lp + "[" + std::to_string(i) + "]", rm, total2, &exact);
    if (exact) given[i] = *exact;
    all_inside = all_inside && exact.has_value();
  }
  ConfigSpec c;
  c.id = rm.samples().encode(o);
  c.snap_distance = std::sqrt(total2);
  if (all_inside) c.lengths = given;
  return c;
}

// The fields of "options", checked in this order; a new option is a row here and a field of
// RequestOptions (or PlanOptions).
struct OptionField {
  const char* name;
  void (*parse)(const json& value, const EngineLimits& limits, int sections, RequestOptions& out);
};

void parseMetric(const json& m, const EngineLimits&, int, RequestOptions& out) {
  if (!m.is_string()) invalid("options.metric must be \"angles\" or \"actuator\"");
  std::string s = m.get<std::string>();
  if (!metricFromName(s, &out.plan.metric))
    invalid("options.metric must be \"angles\" or \"actuator\", got \"" + s + "\"");
}
void parseMaxStep(const json& k, const EngineLimits&, int, RequestOptions& out) {
  if (!k.is_null()) out.plan.max_step = static_cast<int>(integerNumber(k, "options.max_step", 0, 127));
}
void parseArmRadius(const json& a, const EngineLimits&, int, RequestOptions& out) {
  out.plan.arm_radius = finiteNumber(a, "options.arm_radius", 0.0, 1.0);
}
void parseTimeout(const json& t, const EngineLimits& limits, int, RequestOptions& out) {
  out.plan.timeout_ms = finiteNumber(t, "options.timeout_ms", 0.0, limits.max_timeout_ms);
  if (!(out.plan.timeout_ms > 0)) invalid("options.timeout_ms must be > 0");
}
void parseIncludeBackbone(const json& b, const EngineLimits&, int, RequestOptions& out) {
  if (!b.is_boolean()) invalid("options.include_backbone must be true or false");
  out.include_backbone = b.get<bool>();
}

void parseTrajectory(const json& t, const EngineLimits&, int sections, RequestOptions& out) {
  if (!t.is_null()) out.trajectory = parseTrajectoryOptions(t, sections);
}

void parseRefine(const json& m, const EngineLimits&, int, RequestOptions& out) {
  const std::string s = m.is_string() ? m.get<std::string>() : "";
  if (s == "auto")
    out.refine = std::nullopt;
  else if (s == "none")
    out.refine = RefineMode::None;
  else if (s == "cubes")
    out.refine = RefineMode::Cubes;
  else if (s == "free")
    out.refine = RefineMode::Free;
  else
    invalid("options.refine must be \"auto\", \"none\", \"cubes\" or \"free\"");
}

const OptionField kOptionFields[] = {{"metric", parseMetric},
                                     {"max_step", parseMaxStep},
                                     {"arm_radius", parseArmRadius},
                                     {"timeout_ms", parseTimeout},
                                     {"include_backbone", parseIncludeBackbone},
                                     {"trajectory", parseTrajectory},
                                     {"refine", parseRefine}};

// goal.direction [x, y, z] (finite, not zero; normalized) and goal.tolerance_deg in (0, 180], by default
// kDefaultDirectionToleranceDeg; a tolerance without a direction is refused.
std::optional<TipDirection> parseGoalDirection(const json& goal) {
  const json* d = goal.is_object() ? field(goal, "direction") : nullptr;
  const json* t = goal.is_object() ? field(goal, "tolerance_deg") : nullptr;
  if (!d && !t) return std::nullopt;
  if (!d) invalid(ErrorCode::MissingField, "goal.tolerance_deg needs goal.direction");
  if (!d->is_array() || d->size() != 3) invalid("goal.direction must be an array of 3 numbers");
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) v[k] = finiteNumber((*d)[k], "goal.direction[" + std::to_string(k) + "]", -1e6, 1e6);
  if (!(v.norm() > 1e-12)) invalid("goal.direction must not be the zero vector");
  double tolerance = kDefaultDirectionToleranceDeg;
  if (t) {
    tolerance = finiteNumber(*t, "goal.tolerance_deg", 0.0, 180.0);
    if (!(tolerance > 0)) invalid("goal.tolerance_deg must be > 0");
  }
  return makeTipDirection(v, tolerance);
}

}  // namespace

ConfigSpec parseConfig(const json& j, const std::string& path, bool allow_point, const Roadmap& rm) {
  expectObject(j, path, {"id", "lengths", "point"});
  if (j.size() != 1)
    invalid(path + " must have exactly one of " + (allow_point ? "id, lengths, point" : "id, lengths"));
  if (const json* id = field(j, "id")) {
    ConfigSpec c;
    c.id = parseId(*id, path + ".id", rm);
    return c;
  }
  if (const json* lengths = field(j, "lengths")) return parseLengths(*lengths, path + ".lengths", rm);
  if (!allow_point) invalid(path + ".point is not allowed here; give id or lengths");
  ConfigSpec c;
  c.is_point = true;
  c.point = pointField(requireField(j, path, "point"), path + ".point");
  return c;
}

RequestOptions parseOptions(const json* j, const EngineLimits& limits, int sections) {
  RequestOptions r;
  r.max_trajectory_points = limits.max_trajectory_points;
  r.plan.timeout_ms = limits.default_timeout_ms;
  if (!j || j->is_null()) return r;
  std::vector<const char*> names;
  for (const OptionField& f : kOptionFields) names.push_back(f.name);
  expectObjectOf(*j, "options", names);
  for (const OptionField& f : kOptionFields)
    if (const json* value = field(*j, f.name)) f.parse(*value, limits, sections, r);
  return r;
}

double requestedTimeoutMs(const json& req, const EngineLimits& limits) {
  const json* options = req.is_object() ? field(req, "options") : nullptr;
  const json* t = options && options->is_object() ? field(*options, "timeout_ms") : nullptr;
  if (!t || !t->is_number()) return limits.default_timeout_ms;
  const double ms = t->get<double>();
  return ms > 0 && ms <= limits.max_timeout_ms ? ms : limits.default_timeout_ms;
}

QueryRequest parseQueryRequest(const json& req, const Roadmap& rm, const EngineLimits& limits,
                               const Deadline& deadline) {
  expectObject(req, "", {"start", "goal", "obstacles", "scene", "options"});
  QueryRequest q;
  q.start = parseConfig(requireField(req, "", "start"), "start", true, rm);
  const json& goal_json = requireField(req, "", "goal");
  q.goal_direction = parseGoalDirection(goal_json);
  ConfigSpec goal;
  if (q.goal_direction) {
    json position = goal_json;
    position.erase("direction");
    position.erase("tolerance_deg");
    goal = parseConfig(position, "goal", true, rm);
  } else {
    goal = parseConfig(goal_json, "goal", true, rm);
  }
  q.goal = goal.is_point ? goal.point : rm.tip(goal.id);
  // The arm radius only tunes the fields' voxels; the options are checked after the obstacles.
  const json* options = field(req, "options");
  const json* arm_radius = options && options->is_object() ? field(*options, "arm_radius") : nullptr;
  const double radius = arm_radius && arm_radius->is_number() ? std::clamp(arm_radius->get<double>(), 0.0, 1.0) : 0.0;
  q.obstacles = parseObstacles(field(req, "obstacles"), limits.max_obstacles, limits.max_points,
                               fieldOptionsFor(rm, limits, std::isfinite(radius) ? radius : 0.0, deadline));
  q.options = parseOptions(options, limits, rm.robot().sectionCount());
  if (const json* scene = field(req, "scene")) {
    if (!scene->is_string() || !validSceneName(scene->get<std::string>()))
      invalid(
          "scene must be a scene name: 1 to 64 characters of a-z, 0-9, '_' and '-', starting with a letter or digit");
    q.scene = scene->get<std::string>();
  }
  return q;
}

ConfigSpec parseFkRequest(const json& req, const Roadmap& rm) {
  expectObject(req, "", {"config"});
  return parseConfig(requireField(req, "", "config"), "config", false, rm);
}

}  // namespace roadmap
