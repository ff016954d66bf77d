// Requests as the engine reads them: JSON in, checked values out. Every error is a
// RequestError whose message names the field ("options.timeout_ms must lie in ...").
// Pure functions of their arguments; thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "roadmap/api/error.h"
#include "roadmap/collision/distance_field.h"
#include "roadmap/collision/obstacles.h"
#include "roadmap/refine/refine.h"
#include "roadmap/search/planner.h"
#include "roadmap/store/reader.h"
#include "roadmap/trajectory/trajectory.h"

namespace roadmap {

struct EngineLimits {
  size_t max_obstacles = 64;
  size_t max_points = 100000;  // points of all "points" obstacles of one query
  // The point clouds' distance fields (docs/obstacles.md): voxel (0: chosen per cloud) and the memory
  // all fields of one query, or of one scene, hold together (0: no field).
  double field_voxel_size = 0;
  size_t field_max_bytes = size_t{32} << 20;
  int max_json_depth = 32;
  size_t max_parsed_bytes = size_t{256} << 20;  // a request body's parsed document, estimated before it is built
  double default_timeout_ms = 10000;
  double max_timeout_ms = 60000;
  int ik_max_iterations = 500;
  size_t max_trajectory_points = 10000;  // points of one answer's trajectory
  size_t max_batch = 64;                 // queries of one batch
  double max_batch_ms = 60000;           // a batch's whole time, queue waits included (docs/spec.md 10.5)
  size_t max_batch_points = 20000;       // trajectory points of all answers of one batch together
};

// A configuration as a request names it: {"id"}, {"lengths"} (snapped to the nearest
// sample) or, where allowed, {"point"} (every configuration of the point's cube).
struct ConfigSpec {
  bool is_point = false;
  uint32_t id = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::optional<double> snap_distance;  // for lengths: distance to the sample taken
  std::optional<ArmLengths> lengths;    // for lengths: as given (l3 implied), inside the range and ellipses
};

// "options" of plan and ik requests; fields and their checks: the table in request.cpp.
struct RequestOptions {
  PlanOptions plan;
  // options.refine: an explicit mode applied after the exact planner (refined_plan.h), or none for the
  // default "auto", the portfolio answer (portfolio_plan.h).
  std::optional<RefineMode> refine;
  bool include_backbone = false;               // each waypoint also lists 31 backbone points (for drawing)
  std::optional<TrajectoryLimits> trajectory;  // options.trajectory: answer with a timed motion
  size_t max_trajectory_points = 0;            // EngineLimits::max_trajectory_points
};

// The body of /v1/plan and /v1/ik.
struct QueryRequest {
  ConfigSpec start;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  // a goal configuration is replaced by its tip
  std::optional<TipDirection> goal_direction;      // goal.direction and goal.tolerance_deg (docs/spec.md 12.4)
  ObstacleList obstacles;
  std::string scene;  // "scene": the name of an uploaded scene whose obstacles join these; empty: none
  RequestOptions options;
};

// Parses a request body: malformed JSON, nesting deeper than max_depth or a body that is
// not an object become RequestError, and so does (payload_too_large) one whose document would take more
// than max_parsed_bytes, found by a first pass that builds nothing. Never throws anything else.
nlohmann::json parseRequestBody(const std::string& body, int max_depth, size_t max_parsed_bytes = size_t{256} << 20);

// `deadline`: when reading must stop (deadline_exceeded), as the request's deadline counts from its arrival.
QueryRequest parseQueryRequest(const nlohmann::json& request, const Roadmap& roadmap, const EngineLimits& limits,
                               const Deadline& deadline = Deadline());
// The request's options.timeout_ms as far as it can be read, else the default: the deadline parsing spends
// from (the options are checked in full by parseQueryRequest).
double requestedTimeoutMs(const nlohmann::json& request, const EngineLimits& limits);
// The body of /v1/fk: {"config": {"id"} or {"lengths"}}.
ConfigSpec parseFkRequest(const nlohmann::json& request, const Roadmap& roadmap);

// The parts, for endpoints that embed them. `path` is the field's name in messages.
ConfigSpec parseConfig(const nlohmann::json& j, const std::string& path, bool allow_point, const Roadmap& roadmap);
// nullptr: defaults. `sections`: the robot's, which sizes per-actuator trajectory limits.
RequestOptions parseOptions(const nlohmann::json* options, const EngineLimits& limits, int sections);
// Obstacles by "type" through the table in obstacle_json.cpp; nullptr or null: none. Point clouds
// build their distance fields with `field` (an empty region: none), all of them together within
// field.max_bytes (a cloud's field is coarsened, or left out, before it is allocated). Repeated points
// are read once. Throws deadline_exceeded once field.deadline passes.
// A cloud whose points came decoded (a sensor's, docs/http.md): read as the "points" obstacle with the
// "radius" and "voxel_size" of `fields` would be, before the obstacles; `path` names it in messages.
struct DecodedCloud {
  std::vector<Eigen::Vector3d> points;
  const nlohmann::json* fields = nullptr;
  std::string path;
};
ObstacleList parseObstacles(const nlohmann::json* obstacles, size_t max_obstacles, size_t max_points,
                            const DistanceFieldOptions& field = {}, DecodedCloud* first = nullptr);
// The distance field of the point clouds of queries on `roadmap`: over the bounding box of its
// tips grown by a margin the arm's body stays within; reading stops at `deadline`; `pool` (if any)
// shares the building (the same clouds and fields whatever its size).
DistanceFieldOptions fieldOptionsFor(const Roadmap& roadmap, const EngineLimits& limits, double arm_radius,
                                     const Deadline& deadline = Deadline(), ThreadPool* pool = nullptr);

}  // namespace roadmap
