#include "answer.h"

#include "roadmap/robot_json.h"

namespace roadmap {

using nlohmann::json;

namespace {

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

// A roadmap configuration as an answer's waypoint; also its backbone when asked.
json waypointJson(const Roadmap& rm, uint32_t id, bool with_backbone) {
  SectionOrdinals o = rm.ordinals(id);
  ArmPose pose = rm.samples().pose(o);
  json w = poseJson(rm.samples().lengths(o), pose);
  w["id"] = id;
  if (with_backbone) w["backbone"] = backboneJson(pose, rm.robot());
  return w;
}

json startInfo(const ConfigSpec& s) {
  json j = json::object();
  if (s.snap_distance) j["snap_distance"] = *s.snap_distance;
  return j;
}

}  // namespace

json planAnswer(const PlanResult& r, const QueryRequest& q, const Roadmap& rm) {
  json stats = {{"layers", r.stats.layers},
                {"configs", r.stats.configs},
                {"purged", r.stats.purged},
                {"relaxations", r.stats.relaxations},
                {"cube_searches", r.stats.cube_searches},
                {"cubes_blocked", r.stats.cubes_blocked},
                {"time_ms", r.stats.time_ms}};
  json out;
  if (r.status == PlanStatus::NoPath) {
    out = {{"status", "no_path"}, {"reason", reasonName(r.reason)}, {"message", r.detail}};
  } else {
    json cubes = json::array(), waypoints = json::array();
    for (const CubeKey& k : r.cube_path) cubes.push_back(cubeJson(k));
    for (uint32_t id : r.waypoints) waypoints.push_back(waypointJson(rm, id, q.options.include_backbone));
    out = {{"status", "ok"}, {"cost", r.cost}, {"cube_path", cubes}, {"waypoints", waypoints}};
  }
  out["metric"] = metricName(q.options.plan.metric);
  out["start"] = startInfo(q.start);
  out["stats"] = stats;
  out["roadmap"] = rm.id();
  return out;
}

json ikAnswer(const IkResult& r, const QueryRequest& q, const Roadmap& rm) {
  json cubes = json::array(), waypoints = json::array();
  for (const ArmLengths& l : r.iterates) {
    ArmPose pose = forwardKinematics(l, rm.robot());
    json w = poseJson(l, pose);
    w["id"] = nullptr;  // iterates are continuous, not roadmap configurations
    if (q.options.include_backbone) w["backbone"] = backboneJson(pose, rm.robot());
    waypoints.push_back(w);
    cubes.push_back(cubeJson(cubeOf(pose.tip, rm.cubeSize())));
  }
  json out = {{"status", r.success ? "ok" : "failed"}, {"cost", r.cost}, {"metric", metricName(q.options.plan.metric)},
              {"cube_path", cubes}, {"waypoints", waypoints}, {"start", startInfo(q.start)},
              {"stats", {{"iterations", r.iterations}, {"final_error", r.final_error}, {"time_ms", r.time_ms}}},
              {"roadmap", rm.id()}};
  if (!r.success) out["reason"] = r.reason;
  return out;
}

json fkAnswer(const ConfigSpec& c, const Roadmap& rm) {
  json out = waypointJson(rm, c.id, /*with_backbone=*/true);
  out["cube"] = cubeJson(cubeOf(rm.tip(c.id), rm.cubeSize()));
  if (c.snap_distance) out["snap_distance"] = *c.snap_distance;
  out["roadmap"] = rm.id();
  return out;
}

json roadmapAnswer(const RoadmapRecord& r) {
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
