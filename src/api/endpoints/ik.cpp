// POST /v1/ik (docs/spec.md 5, 10.4): the IK baseline from a configuration and, when asked, the trajectory
// through its path. Errors: the request's (request.h), start_configuration_required (a start point),
// deadline_exceeded, too_many_points (trajectory), invalid_field for options.refine (plan only).
#include <optional>

#include "answer.h"
#include "endpoints/endpoints.h"
#include "roadmap/pipeline/plan_answer.h"

namespace roadmap::endpoints {

using nlohmann::json;

namespace {

PlanRequest parse(const Context& c, const json& request, const Deadline& deadline) {
  // Refinement is of the roadmap's answer (docs/spec.md 10.2); the IK baseline answers its own iterates.
  if (request.is_object())
    if (auto o = request.find("options"); o != request.end() && o->is_object() && o->contains("refine"))
      throw RequestError(ErrorCode::InvalidField,
                         "options.refine applies to /v1/plan only; /v1/ik answers the "
                         "IK baseline's own iterates: remove it");
  PlanRequest p;
  p.request = parseQueryRequest(request, c.roadmap, c.limits, deadline);
  if (p.request.start.is_point)
    throw RequestError(ErrorCode::StartConfigurationRequired,
                       "the IK baseline starts from a configuration: give start.id or start.lengths");
  p.scene = attachScene(c, p.request);
  p.query = planQueryOf(p.request);
  p.options = answerOptionsOf(p.request, c.limits);
  return p;
}

json render(const IkAnswer& a, const PlanRequest& k, const Roadmap& rm, bool cancelled) {
  if (a.result.status == PlanStatus::Timeout)
    throw RequestError(ErrorCode::DeadlineExceeded, cancelled ? clientClosedMessage("the query was stopped")
                                                              : "the IK baseline exceeded its deadline");
  if (a.trajectory.refusal) throwRefusal(*a.trajectory.refusal);
  const IkResult& r = a.result;
  const QueryRequest& q = k.request;
  json out = {{"status", statusName(r.status)},
              {"cost", r.cost},
              {"metric", metricName(q.options.plan.metric)},
              {"start", startInfo(q.start)},
              {"stats",
               {{"iterations", r.iterations},
                {"final_error", r.final_error},
                {"time_ms", r.time_ms},
                {"min_clearance", finiteOrNull(r.min_clearance)}}},
              {"roadmap", rm.id()}};
  addPath(out, r.cube_path, r.path, rm, q.options.include_backbone, q.goal_direction.has_value());
  addDirection(out, r.path, q.goal_direction, rm);
  if (a.trajectory.trajectory) out["trajectory"] = renderTrajectory(*a.trajectory.trajectory);
  if (r.status != PlanStatus::Ok) out["reason"] = reasonName(r.reason);
  if (k.scene) out["scene"] = sceneRef(*k.scene);
  return out;
}

}  // namespace

json ik(const Context& c, const json& request) {
  const Deadline deadline = c.bounds.after(requestedTimeoutMs(request, c.limits));
  const PlanRequest k = parse(c, request, deadline);
  const IkAnswer a = answerIk(c.planner, k.query, k.options, PlanBounds{deadline, c.bounds.trajectory_points});
  return render(a, k, c.roadmap, deadline.cancelled());
}

}  // namespace roadmap::endpoints
