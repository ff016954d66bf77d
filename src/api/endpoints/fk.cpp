// POST /v1/fk (docs/spec.md 7): the pose of one roadmap configuration. Errors: the request's
// (parseFkRequest: invalid_field, unknown_field, unknown_configuration, configuration_not_on_robot).
#include "answer.h"
#include "endpoints/endpoints.h"

namespace roadmap::endpoints {

using nlohmann::json;

namespace {

json render(const ConfigSpec& c, const Roadmap& rm) {
  json out = waypointJson({rm.lengths(c.id), c.id}, rm, /*with_backbone=*/true);
  out["cube"] = cubeJson(cubeOf(rm.tip(c.id), rm.cubeSize()));
  // The tip frame of the model (docs/spec.md 12.4): tangent = z axis, normal = x, binormal = y.
  const Eigen::Matrix3d frame = tipFrame(rm.samples().pose(rm.ordinals(c.id)), rm.robot());
  out["tip_frame"] = {{"tangent", vec(frame.col(2))}, {"normal", vec(frame.col(0))}, {"binormal", vec(frame.col(1))}};
  if (c.snap_distance) out["snap_distance"] = *c.snap_distance;
  out["roadmap"] = rm.id();
  return out;
}

}  // namespace

json fk(const Context& c, const json& request) { return render(parseFkRequest(request, c.roadmap), c.roadmap); }

}  // namespace roadmap::endpoints
