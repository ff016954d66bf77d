#include "answer.h"

#include <cmath>

#include "roadmap/api/trajectory_json.h"
#include "roadmap/model/robot_json.h"

namespace roadmap {

using nlohmann::json;

// Arrays and objects are built as the containers nlohmann wraps, reserved and moved in: the answers'
// DOMs build and dump faster than from initializer lists and element-wise push_back (bench/json_bench.cpp).
json vec(const Eigen::Vector3d& v) { return json(json::array_t{json(v[0]), json(v[1]), json(v[2])}); }

json cubeJson(const CubeKey& k) { return json::array({k.x, k.y, k.z}); }

namespace {

json poseJson(const ArmLengths& lengths, const ArmPose& pose) {
  json::array_t l, arcs;
  l.reserve(lengths.size());
  arcs.reserve(lengths.size());
  for (int i = 0; i < lengths.size(); ++i) {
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

}  // namespace

// A roadmap configuration's
// pose comes from the precomputed section transforms, as the builder computed it.
ArmPose waypointPose(const Waypoint& w, const Roadmap& rm) {
  return w.id ? rm.samples().pose(rm.ordinals(*w.id)) : forwardKinematics(w.lengths, rm.robot());
}

json waypointJson(const Waypoint& w, const Roadmap& rm, bool with_backbone) {
  ArmPose pose = waypointPose(w, rm);
  json j = poseJson(w.lengths, pose);
  j["id"] = w.id ? json(*w.id) : json(nullptr);
  if (with_backbone) j["backbone"] = backboneJson(pose, rm.robot());
  return j;
}

void addPath(json& out, const std::vector<CubeKey>& cube_path, const Path& path, const Roadmap& rm, bool with_backbone,
             bool with_tangent) {
  json::array_t cubes, waypoints;
  cubes.reserve(cube_path.size());
  waypoints.reserve(path.waypoints.size());
  for (const CubeKey& k : cube_path) cubes.emplace_back(cubeJson(k));
  for (const Waypoint& w : path.waypoints) {
    waypoints.emplace_back(waypointJson(w, rm, with_backbone));
    if (with_tangent) waypoints.back()["tip_tangent"] = vec(tipTangent(waypointPose(w, rm)));
  }
  out["cube_path"] = json(std::move(cubes));
  out["waypoints"] = json(std::move(waypoints));
}

void addDirection(json& out, const Path& path, const std::optional<TipDirection>& direction, const Roadmap& rm) {
  if (!direction || path.empty()) return;
  const Eigen::Vector3d t = tipTangent(waypointPose(path.waypoints.back(), rm));
  out["tip_direction"] = vec(t);
  out["direction_error_deg"] = direction->errorDeg(t);
}

json finiteOrNull(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }
PlanQuery planQueryOf(QueryRequest& q) {
  PlanQuery pq;
  if (q.start.is_point)
    pq.start_point = q.start.point;
  else
    pq.start_id = q.start.id;
  pq.goal_point = q.goal;
  pq.goal_direction = q.goal_direction;
  pq.obstacles = std::move(q.obstacles);
  pq.options = q.options.plan;
  return pq;
}

AnswerOptions answerOptionsOf(const QueryRequest& q, const EngineLimits& limits) {
  AnswerOptions o;
  o.refine = q.options.refine;
  o.ik_max_iterations = limits.ik_max_iterations;
  o.trajectory = q.options.trajectory;
  o.max_trajectory_points = q.options.max_trajectory_points;
  return o;
}

json startInfo(const ConfigSpec& s) {
  json j = json::object();
  if (s.snap_distance) j["snap_distance"] = *s.snap_distance;
  return j;
}

}  // namespace roadmap
