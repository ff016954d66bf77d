#include "answer.h"

#include <cmath>

#include "roadmap/robot_json.h"
#include "roadmap/trajectory_json.h"

namespace roadmap {

using nlohmann::json;

namespace {

// Arrays and objects are built as the containers nlohmann wraps, reserved and moved in: the answers'
// DOMs build and dump faster than from initializer lists and element-wise push_back (bench/json_bench.cpp).
json vec(const Eigen::Vector3d& v) { return json(json::array_t{json(v[0]), json(v[1]), json(v[2])}); }
json cubeJson(const CubeKey& k) { return json::array({k.x, k.y, k.z}); }

json poseJson(const ArmLengths& lengths, const ArmPose& pose) {
  json::array_t l, arcs;
  l.reserve(kSections);
  arcs.reserve(kSections);
  for (int i = 0; i < kSections; ++i) {
    l.emplace_back(json::array_t{json(lengths[i][0]), json(lengths[i][1]), json(-(lengths[i][0] + lengths[i][1]))});
    json::object_t arc;
    arc.emplace("theta", pose.arcs[i].theta);
    arc.emplace("phi", pose.arcs[i].phi);
    arcs.emplace_back(std::move(arc));
  }
  json::object_t out;
  out.emplace("lengths", std::move(l));
  out.emplace("arcs", std::move(arcs));
  out.emplace("tip", vec(pose.tip));
  return json(std::move(out));
}

constexpr int kBackbonePointsPerSection = 10;

json backboneJson(const ArmPose& pose, const RobotDescription& robot) {
  const std::vector<Eigen::Vector3d> points = backbonePoints(pose, robot, kBackbonePointsPerSection);
  json::array_t pts;
  pts.reserve(points.size());
  for (const Eigen::Vector3d& p : points) pts.emplace_back(vec(p));
  return json(std::move(pts));
}

// A waypoint as an answer lists it; also its backbone when asked. A roadmap configuration's
// pose comes from the precomputed section transforms, as the builder computed it.
json waypointJson(const Waypoint& w, const Roadmap& rm, bool with_backbone) {
  ArmPose pose = w.id ? rm.samples().pose(rm.ordinals(*w.id)) : forwardKinematics(w.lengths, rm.robot());
  json j = poseJson(w.lengths, pose);
  j["id"] = w.id ? json(*w.id) : json(nullptr);
  if (with_backbone) j["backbone"] = backboneJson(pose, rm.robot());
  return j;
}

// The parts every path answer has: "cube_path" and "waypoints".
void addPath(json& out, const std::vector<CubeKey>& cube_path, const Path& path, const Roadmap& rm, bool with_backbone) {
  json::array_t cubes, waypoints;
  cubes.reserve(cube_path.size());
  waypoints.reserve(path.waypoints.size());
  for (const CubeKey& k : cube_path) cubes.emplace_back(cubeJson(k));
  for (const Waypoint& w : path.waypoints) waypoints.emplace_back(waypointJson(w, rm, with_backbone));
  out["cube_path"] = json(std::move(cubes));
  out["waypoints"] = json(std::move(waypoints));
}

// A clearance without obstacles is +inf: null in JSON.
json finiteOrNull(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
// "trajectory" when the request asks for it (options.trajectory) and the path has waypoints.
void addTrajectory(json& out, const Path& path, const QueryRequest& q, const Roadmap& rm, Deadline deadline) {
  if (!q.options.trajectory || path.empty()) return;
  std::vector<ArmLengths> lengths;
  for (const Waypoint& w : path.waypoints) lengths.push_back(w.lengths);
  const ValidityChecker validity(rm.robot(), rm.record().disc, q.obstacles, q.options.plan.arm_radius);
  out["trajectory"] = trajectoryJson(lengths, *q.options.trajectory, validity, deadline, q.options.max_trajectory_points);
}

json planStats(const PlanStats& s) {
  return {{"layers", s.layers},
          {"configs", s.configs},
          {"purged", s.purged},
          {"relaxations", s.relaxations},
          {"cube_searches", s.cube_searches},
          {"cubes_blocked", s.cubes_blocked},
          {"time_ms", s.time_ms},
          {"edges_checked", s.edges_checked},
          {"edges_rejected", s.edges_rejected},
          {"min_clearance", finiteOrNull(s.min_clearance)}};
}

json startInfo(const ConfigSpec& s) {
  json j = json::object();
  if (s.snap_distance) j["snap_distance"] = *s.snap_distance;
  return j;
}

}  // namespace

json planAnswer(const PlanResult& r, const QueryRequest& q, const Roadmap& rm, const RefinedPath* refined,
                Deadline deadline) {
  json out = {{"status", statusName(r.status)}};
  if (r.status == PlanStatus::NoPath) {
    out["reason"] = reasonName(r.reason);
    out["message"] = r.detail;
  } else {
    // The answered path: the refined one when there is one, else the exact layered answer.
    Path path;
    if (refined)
      for (size_t i = 0; i < refined->waypoints.size(); ++i)
        path.waypoints.push_back({refined->waypoints[i], refined->ids[i]});
    const Path& answered = refined ? path : r.path;
    out["cost"] = refined ? refined->cost : r.cost;
    addPath(out, r.cube_path, answered, rm, q.options.include_backbone);
    addTrajectory(out, answered, q, rm, deadline);
  }
  out["metric"] = metricName(q.options.plan.metric);
  out["refine"] = refineModeName(q.options.refine);
  out["start"] = startInfo(q.start);
  out["stats"] = planStats(r.stats);
  if (refined) {
    out["stats"]["roadmap_cost"] = refined->roadmap_cost;
    out["stats"]["refine_ms"] = refined->refine_ms;
    out["stats"]["min_clearance"] = finiteOrNull(refined->min_clearance);  // of the motion answered
  }
  out["roadmap"] = rm.id();
  return out;
}

json ikAnswer(const IkResult& r, const QueryRequest& q, const Roadmap& rm, Deadline deadline) {
  json out = {{"status", statusName(r.status)}, {"cost", r.cost}, {"metric", metricName(q.options.plan.metric)},
              {"start", startInfo(q.start)},
              {"stats", {{"iterations", r.iterations}, {"final_error", r.final_error}, {"time_ms", r.time_ms},
                         {"min_clearance", finiteOrNull(r.min_clearance)}}},
              {"roadmap", rm.id()}};
  addPath(out, r.cube_path, r.path, rm, q.options.include_backbone);
  addTrajectory(out, r.path, q, rm, deadline);
  if (r.status != PlanStatus::Ok) out["reason"] = reasonName(r.reason);
  return out;
}

json fkAnswer(const ConfigSpec& c, const Roadmap& rm) {
  json out = waypointJson({rm.lengths(c.id), c.id}, rm, /*with_backbone=*/true);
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
