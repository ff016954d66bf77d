#include "roadmap/pipeline/plan_answer.h"

namespace roadmap {

namespace {

// The run step's trajectory of an answered path: computed when asked for and the path has waypoints.
TrajectoryOutcome trajectoryOf(const Path& path, const ValidityChecker& validity, const AnswerOptions& options,
                               const MotionClearance& polyline, TrajectoryPointBudget* budget) {
  if (!options.trajectory || path.empty()) return {};
  std::vector<ArmLengths> lengths;
  for (const Waypoint& w : path.waypoints) lengths.push_back(w.lengths);
  return computeTrajectory(lengths, *options.trajectory, validity, options.max_trajectory_points, &polyline, budget);
}

}  // namespace

PlanAnswer completePlanAnswer(PlanResult result, std::optional<RefinedPath> refined, const ValidityChecker& validity,
                              const AnswerOptions& options, TrajectoryPointBudget* budget) {
  PlanAnswer out;
  out.result = std::move(result);
  out.refined = std::move(refined);
  out.optimal = !out.result.deadline_hit;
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
  out.trajectory = trajectoryOf(out.answered, validity, options, certified, budget);
  return out;
}

PlanAnswer answerPlan(const Planner& planner, const PlanQuery& query, const AnswerOptions& options,
                      const PlanBounds& bounds) {
  const ValidityChecker validity = planner.validityOf(query, bounds.deadline);
  if (!options.refine) {  // the default: the portfolio
    PortfolioOptions po;
    po.ik_max_iterations = options.ik_max_iterations;
    PortfolioAnswer a = planPortfolio(planner, query, validity, po);
    if (a.result.status == PlanStatus::Timeout) {
      PlanAnswer out;
      out.result = std::move(a.result);
      return out;
    }
    std::optional<RefinedPath> path;
    if (a.result.status == PlanStatus::Ok) path = a.path;
    PlanAnswer out = completePlanAnswer(a.result, std::move(path), validity, options, bounds.trajectory_points);
    out.optimal = a.optimal;
    out.deadline_hit = a.deadline_hit;
    out.portfolio = std::move(a);
    return out;
  }
  PlanResult r = planner.plan(query, validity);
  if (r.status == PlanStatus::Timeout) {
    PlanAnswer out;
    out.result = std::move(r);
    return out;
  }
  std::optional<RefinedPath> refined;
  if (r.status == PlanStatus::Ok) refined = refineAnswer(planner, query, r, *options.refine, validity);
  const bool cut_short = r.status == PlanStatus::Ok && (r.deadline_hit || bounds.deadline.expired());
  PlanAnswer out = completePlanAnswer(std::move(r), std::move(refined), validity, options, bounds.trajectory_points);
  out.deadline_hit = cut_short;
  return out;
}

IkAnswer answerIk(const Planner& planner, const PlanQuery& query, const AnswerOptions& options,
                  const PlanBounds& bounds) {
  const Roadmap& rm = planner.roadmap();
  const ValidityChecker validity = planner.validityOf(query, bounds.deadline);
  IkOptions opt;
  opt.max_iterations = options.ik_max_iterations;
  opt.deadline = bounds.deadline;
  opt.direction = query.goal_direction;
  IkAnswer out;
  out.result = runIkBaseline(validity, rm.record().disc, rm.lengths(*query.start_id), query.goal_point,
                             query.options.metric, opt);
  if (out.result.status == PlanStatus::Timeout) return out;
  MotionClearance verdict;  // of the motion through the iterates, certified by the IK run
  verdict.min_clearance = out.result.min_clearance;
  verdict.clear = out.result.reason != PlanReason::Collision;
  out.trajectory = trajectoryOf(out.result.path, validity, options, verdict, bounds.trajectory_points);
  return out;
}

}  // namespace roadmap
