// POST /v1/fk (docs/spec.md 7): the pose of a configuration: a roadmap configuration by id, or the lengths
// given, exactly (their nearest roadmap sample beside it, as nearest_id and snap_distance). Errors: the
// request's (parseFkRequest: invalid_field, unknown_field, unknown_configuration, configuration_not_on_robot).
#include "answer.h"
#include "endpoints/endpoints.h"

namespace roadmap::endpoints {

using nlohmann::json;

namespace {

json render(const ConfigSpec& c, const Roadmap& rm) {
  // Lengths that are a sample exactly are that roadmap configuration.
  const bool exact = c.lengths && c.snap_distance && *c.snap_distance > 0;
  const Waypoint w = exact ? Waypoint{*c.lengths, std::nullopt} : Waypoint{rm.lengths(c.id), c.id};
  const ArmPose pose = waypointPose(w, rm);
  json out = waypointJson(w, rm, /*with_backbone=*/true);
  out["cube"] = cubeJson(cubeOf(pose.tip, rm.cubeSize()));
  // The tip frame of the model (docs/spec.md 12.4): tangent = z axis, normal = x, binormal = y.
  const Eigen::Matrix3d frame = tipFrame(pose, rm.robot());
  out["tip_frame"] = {{"tangent", vec(frame.col(2))}, {"normal", vec(frame.col(0))}, {"binormal", vec(frame.col(1))}};
  if (c.snap_distance) out["snap_distance"] = *c.snap_distance;
  if (c.snap_distance) out["nearest_id"] = c.id;
  out["roadmap"] = rm.id();
  return out;
}

}  // namespace

json fk(const Context& c, const json& request) { return render(parseFkRequest(request, c.roadmap), c.roadmap); }

}  // namespace roadmap::endpoints
