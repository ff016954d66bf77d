#include "roadmap/pipeline/refined_plan.h"

#include <limits>

#include "roadmap/ik/ik_baseline.h"

namespace roadmap {

RefinedPath refineAnswer(const Planner& planner, const PlanQuery& query, const PlanResult& answer, RefineMode mode,
                         Deadline deadline, PathSolverFn solver, bool ik_seed) {
  return refineAnswer(planner, query, answer, mode, planner.validityOf(query, std::move(deadline)), solver, ik_seed);
}

RefinedPath refineAnswer(const Planner& planner, const PlanQuery& query, const PlanResult& answer, RefineMode mode,
                         const ValidityChecker& validity, PathSolverFn solver, bool ik_seed) {
  const auto t0 = std::chrono::steady_clock::now();
  const Roadmap& rm = planner.roadmap();
  const Deadline& deadline = validity.deadline();
  RefineRequest rq;
  rq.validity = &validity;
  rq.disc = rm.record().disc;
  rq.metric = query.options.metric;
  rq.mode = mode;
  for (const Waypoint& w : answer.path.waypoints) rq.seed.push_back(w.lengths);
  rq.cube_path = answer.cube_path;
  rq.deadline = deadline;
  rq.solver = solver;
  rq.end_direction = query.goal_direction;
  RefinedPath out;
  if (mode == RefineMode::Free && ik_seed) {
    // The IK baseline's run as one more seed; refinement validates it (goal cube, motions).
    IkOptions opt;
    opt.deadline = deadline;
    opt.direction = query.goal_direction;
    IkResult ik = runIkBaseline(validity, rq.disc, rq.seed[0], query.goal_point, rq.metric, opt);
    if (ik.status == PlanStatus::Ok) {
      std::vector<ArmLengths> iterates;
      for (const Waypoint& w : ik.path.waypoints) iterates.push_back(w.lengths);
      rq.extra_seeds.push_back(iterates);
    }
  }
  RefineResult r = refinePath(rq);
  // Never an answer outside the goal direction's tolerance (docs/spec.md 12.4): the roadmap's answer instead.
  if (r.improved && query.goal_direction &&
      !query.goal_direction->accepts(tipTangentOf(r.waypoints.back(), rm.robot()))) {
    r.improved = false;
    r.waypoints = rq.seed;
    r.seed_index.clear();
    for (size_t i = 0; i < rq.seed.size(); ++i) r.seed_index.push_back(static_cast<int>(i));
  }
  out.waypoints = r.waypoints;
  for (int index : r.seed_index) out.ids.push_back(index >= 0 ? answer.path.waypoints[index].id : std::nullopt);
  out.cost = r.improved ? r.cost : answer.cost;
  out.roadmap_cost = answer.cost;
  out.improved = r.improved;
  out.motions_rejected = r.motions_rejected;
  out.min_clearance = answer.stats.min_clearance;
  if (r.improved && !query.obstacles.empty())
    out.min_clearance = query.options.answer_clearance ? validity.pathClearance(out.waypoints).min_clearance
                                                       : std::numeric_limits<double>::quiet_NaN();
  out.refine_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace roadmap
