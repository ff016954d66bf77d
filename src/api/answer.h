// The pieces every answer is rendered from (private to the api layer): poses, waypoints, paths; and the
// pipeline's query and options of a parsed request. Each endpoint (endpoints/) renders its own answer from
// these. Pure functions; thread-safe.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "roadmap/api/request.h"
#include "roadmap/api/trajectory_json.h"
#include "roadmap/core/path.h"
#include "roadmap/pipeline/plan_answer.h"
#include "roadmap/store/reader.h"

namespace roadmap {

nlohmann::json vec(const Eigen::Vector3d& v);
nlohmann::json cubeJson(const CubeKey& k);
// A waypoint as an answer lists it; also its backbone when asked.
nlohmann::json waypointJson(const Waypoint& w, const Roadmap& rm, bool with_backbone);
// The parts every path answer has: "cube_path" and "waypoints"; with_tangent (a goal with a direction):
// each waypoint also gives its "tip_tangent".
void addPath(nlohmann::json& out, const std::vector<CubeKey>& cube_path, const Path& path, const Roadmap& rm,
             bool with_backbone, bool with_tangent = false);
// A waypoint's pose, from the precomputed transforms for a roadmap configuration.
ArmPose waypointPose(const Waypoint& w, const Roadmap& rm);
// With a goal direction and a path: "tip_direction" (the last waypoint's tip tangent) and
// "direction_error_deg" (its angle to the asked direction); nothing otherwise (docs/spec.md 12.4).
void addDirection(nlohmann::json& out, const Path& path, const std::optional<TipDirection>& direction,
                  const Roadmap& rm);
// A clearance without obstacles is +inf: null in JSON.
nlohmann::json finiteOrNull(double x);
// The answer's "start": its snap_distance when the start was snapped.
nlohmann::json startInfo(const ConfigSpec& s);

// The pipeline's query and options of a parsed plan or IK request (its obstacles moved out of `q`).
PlanQuery planQueryOf(QueryRequest& q);
AnswerOptions answerOptionsOf(const QueryRequest& q, const EngineLimits& limits);

}  // namespace roadmap
