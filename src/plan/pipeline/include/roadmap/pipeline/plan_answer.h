// One plan or IK answer from a parsed query, every step of it: the stages (the portfolio, or the exact
// planner and an explicit refinement), the answered path and, when asked, its trajectory, all over one
// validity checker built for the query. Bounds travel in the arguments. No HTTP or JSON: the api layer
// parses requests into these and renders the answers. Thread-safe (the planner is immutable).
#pragma once

#include <cstddef>
#include <optional>

#include "roadmap/ik/ik_baseline.h"
#include "roadmap/pipeline/answer_trajectory.h"
#include "roadmap/pipeline/portfolio_plan.h"
#include "roadmap/pipeline/refined_plan.h"

namespace roadmap {

struct AnswerOptions {
  // An explicit mode applied after the exact planner (refined_plan.h); none: the portfolio (mode "auto").
  std::optional<RefineMode> refine;
  int ik_max_iterations = 500;                 // of the IK baseline (the IK answer, the portfolio's stage)
  std::optional<TrajectoryLimits> trajectory;  // answer with a timed motion
  size_t max_trajectory_points = 10000;        // points of the answer's trajectory
};

// What bounds one query: its deadline (every step's) and the trajectory points its batch has left.
struct PlanBounds {
  Deadline deadline;
  TrajectoryPointBudget* trajectory_points = nullptr;  // a batch's, shared by its queries; nullptr: none
};

struct PlanAnswer {
  // Ok, NoPath (reason, detail) or Timeout (nothing certified in time: nothing below is set).
  PlanResult result;
  std::optional<RefinedPath> refined;        // of an Ok answer (docs/spec.md 10.2)
  Path answered;                             // the refined path when there is one, else the exact layered answer
  std::optional<PortfolioAnswer> portfolio;  // mode "auto": the portfolio's answer (stage, bounds, time)
  bool optimal = false;                      // the exact layered optimum, refined or not (docs/spec.md 12.1)
  // The deadline cut the answer short (docs/spec.md 12.1): the search stopped at its incumbent, a stage of the
  // default answer did not run or finish, or the refinement stopped early.
  bool deadline_hit = false;
  TrajectoryOutcome trajectory;  // when options.trajectory was given and the answer has a path
};

// Precondition: query.start_id or a start point; the roadmap's ids in range.
PlanAnswer answerPlan(const Planner& planner, const PlanQuery& query, const AnswerOptions& options,
                      const PlanBounds& bounds);

// The tail of a plan answer after search and refinement: the answered path and its trajectory.
PlanAnswer completePlanAnswer(PlanResult result, std::optional<RefinedPath> refined, const ValidityChecker& validity,
                              const AnswerOptions& options, TrajectoryPointBudget* budget);

struct IkAnswer {
  IkResult result;  // Timeout: nothing else set
  TrajectoryOutcome trajectory;
};

// The IK baseline from query.start_id (required) towards query.goal_point (and goal_direction), within
// options.ik_max_iterations; query.options gives the metric and arm radius.
IkAnswer answerIk(const Planner& planner, const PlanQuery& query, const AnswerOptions& options,
                  const PlanBounds& bounds);

}  // namespace roadmap
