// POST /v1/ik (docs/spec.md 5, 10.4): the IK baseline from a configuration and, when asked, the trajectory
// through its path. Errors: the request's (request.h), start_configuration_required (a start point),
// deadline_exceeded, too_many_points (trajectory), invalid_field for options.refine (plan only).
#include <optional>

#include "answer.h"
#include "endpoints/endpoints.h"
#include "roadmap/ik/ik_baseline.h"

namespace roadmap::endpoints {

using nlohmann::json;

namespace {

struct IkRun {
  QueryRequest request;
  IkResult result;
  std::optional<ComputedTrajectory> trajectory;
  std::shared_ptr<const Scene> scene;  // the scene the request named
};

IkRun run(const Context& c, QueryRequest q, const Deadline& deadline) {
  if (q.start.is_point)
    throw RequestError(ErrorCode::StartConfigurationRequired,
                       "the IK baseline starts from a configuration: give start.id or start.lengths");
  IkRun out;
  out.scene = attachScene(c, q);
  out.request = std::move(q);
  const QueryRequest& rq = out.request;
  IkOptions opt;
  opt.max_iterations = c.limits.ik_max_iterations;
  opt.deadline = deadline;
  opt.direction = rq.goal_direction;
  const Roadmap& rm = c.roadmap;
  const ValidityChecker validity(rm.robot(), rm.record().disc, rq.obstacles, rq.options.plan.arm_radius, deadline);
  out.result = runIkBaseline(validity, rm.record().disc, rm.lengths(rq.start.id), rq.goal, rq.options.plan.metric, opt);
  if (out.result.status == PlanStatus::Timeout)
    throw RequestError(ErrorCode::DeadlineExceeded, opt.deadline.cancelled()
                                                        ? "the client closed its connection; the query was stopped"
                                                        : "the IK baseline exceeded its deadline");
  MotionClearance verdict;  // of the motion through the iterates, certified by the IK run
  verdict.min_clearance = out.result.min_clearance;
  verdict.clear = out.result.reason != PlanReason::Collision;
  out.trajectory = trajectoryOf(out.result.path, rq, rm, opt.deadline, &verdict, c.bounds.trajectory_points);
  return out;
}

json render(const IkRun& k, const Roadmap& rm) {
  const IkResult& r = k.result;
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
  if (k.trajectory) out["trajectory"] = renderTrajectory(*k.trajectory);
  if (r.status != PlanStatus::Ok) out["reason"] = reasonName(r.reason);
  if (k.scene) out["scene"] = sceneRef(*k.scene);
  return out;
}

}  // namespace

json ik(const Context& c, const json& request) {
  // Refinement is of the roadmap's answer (docs/spec.md 10.2); the IK baseline answers its own iterates.
  if (request.is_object())
    if (auto o = request.find("options"); o != request.end() && o->is_object() && o->contains("refine"))
      throw RequestError(ErrorCode::InvalidField,
                         "options.refine applies to /v1/plan only; /v1/ik answers the "
                         "IK baseline's own iterates: remove it");
  const Deadline deadline = c.bounds.after(requestedTimeoutMs(request, c.limits));
  return render(run(c, parseQueryRequest(request, c.roadmap, c.limits, deadline), deadline), c.roadmap);
}

}  // namespace roadmap::endpoints
