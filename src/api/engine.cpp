#include "roadmap/engine.h"

#include <algorithm>
#include <cmath>

#include "api/request_fields.h"
#include "roadmap/refined_plan.h"

namespace roadmap {

using nlohmann::json;

json errorBody(const std::string& code, const std::string& message) {
  return {{"error", {{"code", code}, {"message", message}}}};
}

namespace {
// A SAX consumer that keeps nothing but the parser's error, to name what is wrong.
struct ErrorOnlySax : nlohmann::json_sax<json> {
  std::string message;
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override {
    message = e.what();
    return false;
  }
};
}  // namespace

json parseRequestBody(const std::string& body, int max_depth) {
  bool too_deep = false;
  json::parser_callback_t limit = [&](int depth, json::parse_event_t event, json&) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
        depth >= max_depth) {
      too_deep = true;
      return false;
    }
    return !too_deep;
  };
  json j = json::parse(body, limit, /*allow_exceptions=*/false);
  if (too_deep) invalid("nesting_too_deep", "JSON nesting is deeper than " + std::to_string(max_depth) + " levels");
  if (j.is_discarded()) {
    ErrorOnlySax sax;
    json::sax_parse(body, &sax);
    invalid("malformed_json", "the request body is not valid JSON: " + sax.message);
  }
  if (!j.is_object()) invalid("invalid_field", "the request must be a JSON object");
  return j;
}

namespace {

struct ConfigSpec {
  bool is_point = false;
  uint32_t id = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::optional<double> snap_distance;  // for lengths
};

ConfigSpec parseConfig(const json& j, const std::string& path, bool allow_point, const Roadmap& rm) {
  expectObject(j, path, {"id", "lengths", "point"});
  if (j.size() != 1)
    invalid("invalid_field", path + " must have exactly one of " + (allow_point ? "id, lengths, point" : "id, lengths"));
  ConfigSpec c;
  if (const json* id = field(j, "id")) {
    int64_t v = integerNumber(*id, path + ".id", 0, std::numeric_limits<int64_t>::max());
    if (static_cast<uint64_t>(v) >= rm.configurationCount())
      throw ApiError(422, "unknown_configuration",
                     path + ".id " + std::to_string(v) + " is not a configuration of this roadmap (ids are 0 to " +
                         std::to_string(rm.configurationCount() - 1) + ")");
    c.id = static_cast<uint32_t>(v);
  } else if (const json* lengths = field(j, "lengths")) {
    const std::string lp = path + ".lengths";
    if (!lengths->is_array() || lengths->size() != kSections)
      invalid("invalid_field", lp + " must be an array of 3 sections");
    const SampleSet& samples = rm.samples();
    const Discretization& disc = rm.record().disc;
    const double step = (disc.length_max - disc.length_min) / (disc.samples_per_actuator - 1);
    SectionOrdinals o;
    double total2 = 0;
    for (int i = 0; i < kSections; ++i) {
      const json& sec = (*lengths)[i];
      std::string sp = lp + "[" + std::to_string(i) + "]";
      if (!sec.is_array() || (sec.size() != 2 && sec.size() != 3))
        invalid("invalid_field", sp + " must be [l1, l2] or [l1, l2, l3]");
      double l1 = finiteNumber(sec[0], sp + "[0]", -1.0, 1.0), l2 = finiteNumber(sec[1], sp + "[1]", -1.0, 1.0);
      if (sec.size() == 3) {
        double l3 = finiteNumber(sec[2], sp + "[2]", -1.0, 1.0);
        if (std::abs(l1 + l2 + l3) > 1e-9)
          throw ApiError(422, "configuration_not_on_robot", sp + ": l3 must equal -(l1 + l2) (inextensible backbone)");
      }
      double dist = 0;
      o.s[i] = samples.nearest(l1, l2, &dist);
      if (dist > 1.5 * step)
        throw ApiError(422, "configuration_not_on_robot",
                       sp + " lies " + json(dist).dump() + " m from the nearest valid sample: outside the actuator range "
                            "or the valid ellipse");
      total2 += dist * dist;
    }
    c.id = samples.encode(o);
    c.snap_distance = std::sqrt(total2);
  } else {
    if (!allow_point) invalid("invalid_field", path + ".point is not allowed here; give id or lengths");
    c.is_point = true;
    c.point = pointField(requireField(j, path, "point"), path + ".point");
  }
  return c;
}

ObstacleList parseObstacles(const json* j, size_t max_obstacles) {
  ObstacleList out;
  if (!j || j->is_null()) return out;
  if (!j->is_array()) invalid("invalid_field", "obstacles must be an array");
  if (j->size() > max_obstacles)
    invalid("too_many_obstacles",
            "obstacles holds " + std::to_string(j->size()) + " entries, at most " + std::to_string(max_obstacles));
  for (size_t k = 0; k < j->size(); ++k) {
    const json& o = (*j)[k];
    std::string p = "obstacles[" + std::to_string(k) + "]";
    expectObject(o, p, {"type", "center", "radius"});
    const json& type = requireField(o, p, "type");
    if (!type.is_string() || type.get<std::string>() != "sphere")
      invalid("invalid_field", p + ".type must be \"sphere\"");
    Eigen::Vector3d c = pointField(requireField(o, p, "center"), p + ".center");
    double r = finiteNumber(requireField(o, p, "radius"), p + ".radius", 0.0, 100.0);
    if (!(r > 0)) invalid("invalid_field", p + ".radius must be > 0");
    out.push_back(std::make_shared<Sphere>(c, r));
  }
  return out;
}

struct RequestOptions {
  PlanOptions plan;
  bool include_backbone = false;  // each waypoint also lists 31 backbone points (for drawing)
};

RequestOptions parseOptions(const json* j, const EngineLimits& limits) {
  RequestOptions r;
  PlanOptions& o = r.plan;
  o.timeout_ms = limits.default_timeout_ms;
  if (!j || j->is_null()) return r;
  expectObject(*j, "options", {"metric", "max_step", "arm_radius", "timeout_ms", "include_backbone", "refine"});
  if (const json* m = field(*j, "refine")) {
    const std::string s = m->is_string() ? m->get<std::string>() : "";
    if (s == "none") o.refine = RefineMode::None;
    else if (s == "cubes") o.refine = RefineMode::Cubes;
    else if (s == "free") o.refine = RefineMode::Free;
    else invalid("invalid_field", "options.refine must be \"none\", \"cubes\" or \"free\"");
  }
  if (const json* m = field(*j, "metric")) {
    if (!m->is_string()) invalid("invalid_field", "options.metric must be \"angles\" or \"actuator\"");
    std::string s = m->get<std::string>();
    if (s == "angles") o.metric = Metric::Angles;
    else if (s == "actuator") o.metric = Metric::Actuator;
    else invalid("invalid_field", "options.metric must be \"angles\" or \"actuator\", got \"" + s + "\"");
  }
  if (const json* k = field(*j, "max_step"); k && !k->is_null())
    o.max_step = static_cast<int>(integerNumber(*k, "options.max_step", 0, 127));
  if (const json* a = field(*j, "arm_radius")) o.arm_radius = finiteNumber(*a, "options.arm_radius", 0.0, 1.0);
  if (const json* t = field(*j, "timeout_ms")) {
    o.timeout_ms = finiteNumber(*t, "options.timeout_ms", 0.0, limits.max_timeout_ms);
    if (!(o.timeout_ms > 0)) invalid("invalid_field", "options.timeout_ms must be > 0");
  }
  if (const json* b = field(*j, "include_backbone")) {
    if (!b->is_boolean()) invalid("invalid_field", "options.include_backbone must be true or false");
    r.include_backbone = b->get<bool>();
  }
  return r;
}

const char* metricName(Metric m) { return m == Metric::Angles ? "angles" : "actuator"; }

json vec(const Eigen::Vector3d& v) { return json::array({v[0], v[1], v[2]}); }
json cubeJson(const CubeKey& k) { return json::array({k.x, k.y, k.z}); }

json poseJson(const ArmLengths& lengths, const ArmPose& pose) {
  json l = json::array(), arcs = json::array();
  for (int i = 0; i < kSections; ++i) {
    l.push_back({lengths[i][0], lengths[i][1], -(lengths[i][0] + lengths[i][1])});
    arcs.push_back({{"theta", pose.arcs[i].theta}, {"phi", pose.arcs[i].phi}});
  }
  return {{"lengths", l}, {"arcs", arcs}, {"tip", vec(pose.tip)}};
}

constexpr int kBackbonePointsPerSection = 10;

json backboneJson(const ArmPose& pose, const RobotDescription& robot) {
  json pts = json::array();
  for (const Eigen::Vector3d& p : backbonePoints(pose, robot, kBackbonePointsPerSection)) pts.push_back(vec(p));
  return pts;
}

// A roadmap configuration as an answer's waypoint; also its cube and backbone when asked.
json waypointJson(const Roadmap& rm, uint32_t id, bool with_backbone) {
  SectionOrdinals o = rm.ordinals(id);
  ArmPose pose = rm.samples().pose(o);
  json w = poseJson(rm.samples().lengths(o), pose);
  w["id"] = id;
  if (with_backbone) w["backbone"] = backboneJson(pose, rm.robot());
  return w;
}

// A waypoint of a refined answer: a roadmap sample keeps its id, a new configuration has id null.
json refinedWaypointJson(const Roadmap& rm, const ArmLengths& lengths, std::optional<uint32_t> id, bool with_backbone) {
  if (id) return waypointJson(rm, *id, with_backbone);
  ArmPose pose = forwardKinematics(lengths, rm.robot());
  json w = poseJson(lengths, pose);
  w["id"] = nullptr;
  if (with_backbone) w["backbone"] = backboneJson(pose, rm.robot());
  return w;
}

struct ParsedQuery {
  ConfigSpec start;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  ObstacleList obstacles;
  PlanOptions options;
  bool include_backbone = false;
};

ParsedQuery parseQuery(const json& req, const Roadmap& rm, const EngineLimits& limits) {
  expectObject(req, "", {"start", "goal", "obstacles", "options"});
  ParsedQuery q;
  q.start = parseConfig(requireField(req, "", "start"), "start", true, rm);
  ConfigSpec goal = parseConfig(requireField(req, "", "goal"), "goal", true, rm);
  q.goal = goal.is_point ? goal.point : rm.tip(goal.id);
  q.obstacles = parseObstacles(field(req, "obstacles"), limits.max_obstacles);
  RequestOptions options = parseOptions(field(req, "options"), limits);
  q.options = options.plan;
  q.include_backbone = options.include_backbone;
  return q;
}

json startInfo(const ConfigSpec& s) {
  json j = json::object();
  if (s.snap_distance) j["snap_distance"] = *s.snap_distance;
  return j;
}

// A clearance without obstacles is +inf: null in JSON.
json finiteOrNull(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

}  // namespace

Engine::Engine(std::shared_ptr<const Roadmap> roadmap, ThreadPool* pool, EngineLimits limits)
    : roadmap_(std::move(roadmap)), planner_(roadmap_, pool), limits_(limits) {}

json Engine::plan(const json& req) const {
  ParsedQuery pq = parseQuery(req, *roadmap_, limits_);
  PlanQuery q;
  if (pq.start.is_point) q.start_point = pq.start.point;
  else q.start_id = pq.start.id;
  q.goal_point = pq.goal;
  q.obstacles = pq.obstacles;
  q.options = pq.options;
  const auto started = std::chrono::steady_clock::now();
  PlanResult r = planner_.plan(q);
  if (r.status == PlanStatus::Timeout) throw ApiError(504, "deadline_exceeded", r.detail);
  std::optional<RefinedPath> refined;
  if (r.status == PlanStatus::Ok)
    refined = refineAnswer(planner_, q, r, q.options.refine,
                           started + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                         std::chrono::duration<double, std::milli>(q.options.timeout_ms)));
  json stats = {{"layers", r.stats.layers},
                {"configs", r.stats.configs},
                {"purged", r.stats.purged},
                {"relaxations", r.stats.relaxations},
                {"cube_searches", r.stats.cube_searches},
                {"cubes_blocked", r.stats.cubes_blocked},
                {"time_ms", r.stats.time_ms},
                {"edges_checked", r.stats.edges_checked},
                {"edges_rejected", r.stats.edges_rejected},
                {"min_clearance", finiteOrNull(r.stats.min_clearance)}};
  json out;
  if (r.status == PlanStatus::NoPath) {
    out = {{"status", "no_path"}, {"reason", reasonName(r.reason)}, {"message", r.detail}};
  } else {
    json cubes = json::array(), waypoints = json::array();
    for (const CubeKey& k : r.cube_path) cubes.push_back(cubeJson(k));
    for (size_t i = 0; i < refined->waypoints.size(); ++i)
      waypoints.push_back(refinedWaypointJson(*roadmap_, refined->waypoints[i], refined->ids[i], pq.include_backbone));
    out = {{"status", "ok"}, {"cost", refined->cost}, {"cube_path", cubes}, {"waypoints", waypoints}};
    stats["roadmap_cost"] = refined->roadmap_cost;
    stats["refine_ms"] = refined->refine_ms;
    stats["min_clearance"] = finiteOrNull(refined->min_clearance);  // of the motion answered
  }
  out["metric"] = metricName(q.options.metric);
  out["refine"] = refineModeName(q.options.refine);
  out["start"] = startInfo(pq.start);
  out["stats"] = stats;
  out["roadmap"] = roadmap_->id();
  return out;
}

json Engine::ik(const json& req) const {
  ParsedQuery pq = parseQuery(req, *roadmap_, limits_);
  if (pq.start.is_point)
    throw ApiError(422, "start_configuration_required",
                   "the IK baseline starts from a configuration: give start.id or start.lengths");
  IkOptions opt;
  opt.max_iterations = limits_.ik_max_iterations;
  opt.timeout_ms = pq.options.timeout_ms;
  ArmLengths start = roadmap_->lengths(pq.start.id);
  IkResult r = runIkBaseline(roadmap_->robot(), roadmap_->record().disc, start, pq.goal, pq.obstacles,
                             pq.options.arm_radius, pq.options.metric, opt);
  if (r.reason == "timeout") throw ApiError(504, "deadline_exceeded", "the IK baseline exceeded its deadline");
  json cubes = json::array(), waypoints = json::array();
  for (const ArmLengths& l : r.iterates) {
    ArmPose pose = forwardKinematics(l, roadmap_->robot());
    json w = poseJson(l, pose);
    w["id"] = nullptr;  // iterates are continuous, not roadmap configurations
    if (pq.include_backbone) w["backbone"] = backboneJson(pose, roadmap_->robot());
    waypoints.push_back(w);
    cubes.push_back(cubeJson(cubeOf(pose.tip, roadmap_->cubeSize())));
  }
  json out = {{"status", r.success ? "ok" : "failed"}, {"cost", r.cost}, {"metric", metricName(pq.options.metric)},
              {"cube_path", cubes}, {"waypoints", waypoints}, {"start", startInfo(pq.start)},
              {"stats", {{"iterations", r.iterations}, {"final_error", r.final_error}, {"time_ms", r.time_ms},
                         {"min_clearance", finiteOrNull(r.min_clearance)}}},
              {"roadmap", roadmap_->id()}};
  if (!r.success) out["reason"] = r.reason;
  return out;
}

json Engine::fk(const json& req) const {
  expectObject(req, "", {"config"});
  ConfigSpec c = parseConfig(requireField(req, "", "config"), "config", false, *roadmap_);
  json out = waypointJson(*roadmap_, c.id, /*with_backbone=*/true);
  out["cube"] = cubeJson(cubeOf(roadmap_->tip(c.id), roadmap_->cubeSize()));
  if (c.snap_distance) out["snap_distance"] = *c.snap_distance;
  out["roadmap"] = roadmap_->id();
  return out;
}

json Engine::roadmapInfo() const {
  const RoadmapRecord& r = roadmap_->record();
  json shards = json::array();
  for (const ShardRecord& s : r.shards)
    shards.push_back({{"file", s.file_name}, {"cubes", {s.cube_begin, s.cube_end}}, {"ids", s.id_count},
                      {"bytes", s.bytes}, {"checksum", s.checksum}});
  return {{"id", r.id},
          {"fingerprint", r.fingerprint},
          {"format_version", r.format_version},
          {"robot", robotToJson(r.robot)},
          {"discretization", discretizationToJson(r.disc)},
          {"samples_per_section", r.samples_per_section},
          {"configurations", r.configurations},
          {"cube_size", r.disc.cube_size},
          {"bounding_box", {{"min", vec(r.bbox_min)}, {"max", vec(r.bbox_max)}}},
          {"grid", {{"origin", cubeJson(r.grid.origin)}, {"dims", {r.grid.nx, r.grid.ny, r.grid.nz}}}},
          {"nonempty_cubes", r.nonempty_cubes},
          {"shards", shards},
          {"created_at", r.created_at},
          {"completed_at", r.completed_at},
          {"build_seconds", r.build_seconds}};
}

}  // namespace roadmap
