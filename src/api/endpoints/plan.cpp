// POST /v1/plan (docs/spec.md 4, 10.2, 10.4): the layered roadmap query, its refinement and, when asked, the
// trajectory through the answered path. Errors: the request's (request.h), deadline_exceeded (search,
// refinement or trajectory), too_many_points (trajectory).
#include <optional>

#include "answer.h"
#include "endpoints/endpoints.h"
#include "roadmap/refined_plan.h"

namespace roadmap::endpoints {

using nlohmann::json;

namespace {

// Everything the plan endpoint computed for one request.
struct PlanRun {
  QueryRequest request;
  PlanResult result;
  std::optional<RefinedPath> refined;  // of an Ok answer (docs/spec.md 10.2)
  Path answered;                       // the refined path when there is one, else the exact layered answer
  std::optional<ComputedTrajectory> trajectory;
};

PlanRun run(const Context& c, QueryRequest q) {
  PlanRun out;
  out.request = std::move(q);
  const QueryRequest& rq = out.request;
  PlanQuery pq;
  if (rq.start.is_point) pq.start_point = rq.start.point;
  else pq.start_id = rq.start.id;
  pq.goal_point = rq.goal;
  pq.obstacles = rq.obstacles;
  pq.options = rq.options.plan;
  const Deadline deadline = Deadline::afterMs(pq.options.timeout_ms);  // one for every stage of the query
  out.result = c.planner.plan(pq, deadline);
  const PlanResult& r = out.result;
  if (r.status == PlanStatus::Timeout) throw RequestError(ErrorCode::DeadlineExceeded, r.detail);
  if (r.status == PlanStatus::NoPath) return out;
  if (r.status == PlanStatus::Ok) {
    out.refined = refineAnswer(c.planner, pq, r, rq.options.refine, deadline);
    for (size_t i = 0; i < out.refined->waypoints.size(); ++i)
      out.answered.waypoints.push_back({out.refined->waypoints[i], out.refined->ids[i]});
  } else {
    out.answered = r.path;
  }
  out.trajectory = trajectoryOf(out.answered, rq, c.roadmap, deadline);
  return out;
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

json render(const PlanRun& p, const Roadmap& rm) {
  const PlanResult& r = p.result;
  const QueryRequest& q = p.request;
  const RefinedPath* refined = p.refined ? &*p.refined : nullptr;
  json out = {{"status", statusName(r.status)}};
  if (r.status == PlanStatus::NoPath) {
    out["reason"] = reasonName(r.reason);
    out["message"] = r.detail;
  } else {
    out["cost"] = refined ? refined->cost : r.cost;
    addPath(out, r.cube_path, p.answered, rm, q.options.include_backbone);
    if (p.trajectory) out["trajectory"] = renderTrajectory(*p.trajectory);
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

}  // namespace

json plan(const Context& c, const json& request) {
  return render(run(c, parseQueryRequest(request, c.roadmap, c.limits)), c.roadmap);
}

}  // namespace roadmap::endpoints
