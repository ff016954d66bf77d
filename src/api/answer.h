// The pieces every answer is rendered from (private to the api layer): poses, waypoints, paths.
// Each endpoint (endpoints/) renders its own answer from these. Pure functions; thread-safe.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "roadmap/path.h"
#include "roadmap/reader.h"
#include "roadmap/request.h"
#include "roadmap/trajectory_json.h"

namespace roadmap {

nlohmann::json vec(const Eigen::Vector3d& v);
nlohmann::json cubeJson(const CubeKey& k);
// A waypoint as an answer lists it; also its backbone when asked.
nlohmann::json waypointJson(const Waypoint& w, const Roadmap& rm, bool with_backbone);
// The parts every path answer has: "cube_path" and "waypoints".
void addPath(nlohmann::json& out, const std::vector<CubeKey>& cube_path, const Path& path, const Roadmap& rm,
             bool with_backbone);
// A clearance without obstacles is +inf: null in JSON.
nlohmann::json finiteOrNull(double x);
// The answer's "start": its snap_distance when the start was snapped.
nlohmann::json startInfo(const ConfigSpec& s);

// The run step's trajectory of an answered path: computed when the request asks for it
// (options.trajectory) and the path has waypoints, else empty; polyline as for computeTrajectory.
// Throws as computeTrajectory.
std::optional<ComputedTrajectory> trajectoryOf(const Path& path, const QueryRequest& q, const Roadmap& rm,
                                               Deadline deadline, const MotionClearance* polyline);

}  // namespace roadmap
