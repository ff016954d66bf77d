// POST /v1/plan (docs/spec.md 4, 10.2, 10.4): the layered roadmap query, its refinement and, when asked, the
// trajectory through the answered path. Errors: the request's (request.h), deadline_exceeded (search,
// refinement or trajectory), too_many_points (trajectory).
#include <optional>

#include "answer.h"
#include "endpoints/endpoints.h"
#include "roadmap/pipeline/portfolio_plan.h"
#include "roadmap/pipeline/refined_plan.h"

namespace roadmap::endpoints {

using nlohmann::json;

namespace {

PlanRun runWithObstacles(const Context& c, QueryRequest q, const Deadline& deadline) {
  PlanQuery pq;
  if (q.start.is_point)
    pq.start_point = q.start.point;
  else
    pq.start_id = q.start.id;
  pq.goal_point = q.goal;
  pq.goal_direction = q.goal_direction;
  pq.obstacles = q.obstacles;
  pq.options = q.options.plan;
  if (!q.options.refine) {  // the default: the portfolio
    PortfolioOptions po;
    po.ik_max_iterations = c.limits.ik_max_iterations;
    PortfolioAnswer a = planPortfolio(c.planner, pq, deadline, po);
    if (a.result.status == PlanStatus::Timeout)
      throw RequestError(ErrorCode::DeadlineExceeded, deadline.cancelled()
                                                          ? "the client closed its connection; the query was stopped"
                                                          : a.result.detail);
    std::optional<RefinedPath> path;
    if (a.result.status == PlanStatus::Ok) path = a.path;
    PlanResult r = a.result;
    const bool cut_short = a.deadline_hit;
    PlanRun out =
        finishPlanRun(std::move(q), std::move(r), std::move(path), c.roadmap, deadline, c.bounds.trajectory_points);
    out.portfolio = std::move(a);
    out.deadline_hit = cut_short;
    return out;
  }
  PlanResult r = c.planner.plan(pq, deadline);
  if (r.status == PlanStatus::Timeout)
    throw RequestError(ErrorCode::DeadlineExceeded,
                       deadline.cancelled() ? "the client closed its connection; the query was stopped" : r.detail);
  std::optional<RefinedPath> refined;
  if (r.status == PlanStatus::Ok) refined = refineAnswer(c.planner, pq, r, *q.options.refine, deadline);
  const bool cut_short = r.status == PlanStatus::Ok && (r.deadline_hit || deadline.expired());
  PlanRun out =
      finishPlanRun(std::move(q), std::move(r), std::move(refined), c.roadmap, deadline, c.bounds.trajectory_points);
  out.deadline_hit = cut_short;
  return out;
}

PlanRun run(const Context& c, QueryRequest q, const Deadline& deadline) {
  std::shared_ptr<const Scene> scene = attachScene(c, q);
  PlanRun out = runWithObstacles(c, std::move(q), deadline);
  out.scene = std::move(scene);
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

}  // namespace

json renderPlan(const PlanRun& p, const Roadmap& rm) {
  const PlanResult& r = p.result;
  const QueryRequest& q = p.request;
  const RefinedPath* refined = p.refined ? &*p.refined : nullptr;
  json out = {{"status", statusName(r.status)}};
  if (r.status == PlanStatus::NoPath) {
    out["reason"] = reasonName(r.reason);
    out["message"] = r.detail;
  } else {
    out["cost"] = refined ? refined->cost : r.cost;
    // The exact layered optimum, refined or not (docs/spec.md 12.1): every explicit mode's answer, and the
    // default's when the roadmap stage produced it.
    out["optimal"] = p.portfolio ? p.portfolio->optimal : !r.deadline_hit;
    addPath(out, r.cube_path, p.answered, rm, q.options.include_backbone, q.goal_direction.has_value());
    addDirection(out, p.answered, q.goal_direction, rm);
    if (p.trajectory) out["trajectory"] = renderTrajectory(*p.trajectory);
  }
  out["metric"] = metricName(q.options.plan.metric);
  out["refine"] = q.options.refine ? refineModeName(*q.options.refine) : "auto";
  out["start"] = startInfo(q.start);
  out["stats"] = planStats(r.stats);
  if (p.deadline_hit) out["stats"]["deadline_hit"] = true;  // present only then: answers on time are unchanged
  if (p.portfolio) {  // the default answer: what is known of it (docs/spec.md 12.6)
    const PortfolioAnswer& a = *p.portfolio;
    out["stats"]["time_ms"] = a.ms;
    out["stats"]["stage"] = stageName(a.stage);
    out["stats"]["roadmap_lower_bound"] = finiteOrNull(a.lower_bound);
    out["stats"]["roadmap_cost"] = a.roadmap_cost ? json(*a.roadmap_cost) : json(nullptr);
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

PlanRun finishPlanRun(QueryRequest request, PlanResult result, std::optional<RefinedPath> refined, const Roadmap& rm,
                      Deadline deadline, TrajectoryPointBudget* budget) {
  PlanRun out{std::move(request), std::move(result), std::move(refined), Path(), std::nullopt, std::nullopt, nullptr};
  if (out.result.status == PlanStatus::NoPath) return out;
  if (out.refined) {
    for (size_t i = 0; i < out.refined->waypoints.size(); ++i)
      out.answered.waypoints.push_back({out.refined->waypoints[i], out.refined->ids[i]});
  } else {
    out.answered = out.result.path;
  }
  // The answered motion is certified (docs/spec.md 10.1): the trajectory step may fall back on it.
  MotionClearance certified;
  certified.min_clearance = out.refined ? out.refined->min_clearance : out.result.stats.min_clearance;
  out.trajectory = trajectoryOf(out.answered, out.request, rm, deadline, &certified, budget);
  return out;
}

json plan(const Context& c, const json& request) {
  // One deadline for every stage of the query, reading its body included, counted from its arrival and
  // within the caller's bound (a batch's total time, a client gone).
  const Deadline deadline = c.bounds.after(requestedTimeoutMs(request, c.limits));
  return renderPlan(run(c, parseQueryRequest(request, c.roadmap, c.limits, deadline), deadline), c.roadmap);
}

}  // namespace roadmap::endpoints
