// POST /v1/plan (docs/spec.md 4, 10.2, 10.4): the layered roadmap query, its refinement and, when asked, the
// trajectory through the answered path. Errors: the request's (request.h), deadline_exceeded (search,
// refinement or trajectory), too_many_points (trajectory).
#include <optional>

#include "answer.h"
#include "endpoints/endpoints.h"
#include "roadmap/pipeline/plan_answer.h"

namespace roadmap::endpoints {

using nlohmann::json;

namespace {

PlanRequest parse(const Context& c, const json& request, const Deadline& deadline) {
  PlanRequest p;
  p.request = parseQueryRequest(request, c.roadmap, c.limits, deadline);
  p.scene = attachScene(c, p.request);
  p.query = planQueryOf(p.request);
  p.options = answerOptionsOf(p.request, c.limits);
  return p;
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

}  // namespace

json renderPlan(const PlanAnswer& a, const PlanRequest& p, const Roadmap& rm, bool cancelled) {
  const PlanResult& r = a.result;
  if (r.status == PlanStatus::Timeout)
    throw RequestError(ErrorCode::DeadlineExceeded,
                       cancelled ? clientClosedMessage("the query was stopped") : r.detail);
  if (a.trajectory.refusal) throwRefusal(*a.trajectory.refusal);
  const QueryRequest& q = p.request;
  const RefinedPath* refined = a.refined ? &*a.refined : nullptr;
  json out = {{"status", statusName(r.status)}};
  if (r.status == PlanStatus::NoPath) {
    out["reason"] = reasonName(r.reason);
    out["message"] = r.detail;
  } else {
    out["cost"] = refined ? refined->cost : r.cost;
    // The exact layered optimum, refined or not (docs/spec.md 12.1): every explicit mode's answer, and the
    // default's when the roadmap stage produced it.
    out["optimal"] = a.optimal;
    addPath(out, r.cube_path, a.answered, rm, q.options.include_backbone, q.goal_direction.has_value());
    addDirection(out, a.answered, q.goal_direction, rm);
    if (a.trajectory.trajectory) out["trajectory"] = renderTrajectory(*a.trajectory.trajectory);
  }
  out["metric"] = metricName(q.options.plan.metric);
  out["refine"] = q.options.refine ? refineModeName(*q.options.refine) : "auto";
  out["start"] = startInfo(q.start);
  out["stats"] = planStats(r.stats);
  if (a.deadline_hit) out["stats"]["deadline_hit"] = true;  // present only then: answers on time are unchanged
  if (a.portfolio) {  // the default answer: what is known of it (docs/spec.md 12.6)
    const PortfolioAnswer& f = *a.portfolio;
    out["stats"]["time_ms"] = f.ms;
    out["stats"]["stage"] = stageName(f.stage);
    out["stats"]["roadmap_lower_bound"] = finiteOrNull(f.lower_bound);
    out["stats"]["roadmap_cost"] = f.roadmap_cost ? json(*f.roadmap_cost) : json(nullptr);
    if (refined) {
      out["stats"]["refine_ms"] = refined->refine_ms;
      out["stats"]["min_clearance"] = finiteOrNull(refined->min_clearance);  // of the motion answered
    }
  } else if (refined) {
    out["stats"]["roadmap_cost"] = refined->roadmap_cost;
    out["stats"]["refine_ms"] = refined->refine_ms;
    out["stats"]["min_clearance"] = finiteOrNull(refined->min_clearance);  // of the motion answered
  }
  if (p.scene) out["scene"] = sceneRef(*p.scene);
  out["roadmap"] = rm.id();
  return out;
}

json plan(const Context& c, const json& request) {
  // One deadline for every stage of the query, reading its body included, counted from its arrival and
  // within the caller's bound (a batch's total time, a client gone).
  const Deadline deadline = c.bounds.after(requestedTimeoutMs(request, c.limits));
  const PlanRequest p = parse(c, request, deadline);
  const PlanAnswer a = answerPlan(c.planner, p.query, p.options, PlanBounds{deadline, c.bounds.trajectory_points});
  return renderPlan(a, p, c.roadmap, deadline.cancelled());
}

}  // namespace roadmap::endpoints
