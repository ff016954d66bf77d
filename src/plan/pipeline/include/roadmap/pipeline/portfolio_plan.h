// The default answer, mode "auto" (docs/spec.md 12.6): the cheapest certified path found within the
// query's deadline from a portfolio, in a fixed order so that the answer does not depend on the thread
// count (the deadline aside):
//   direct    the cheapest single certified motion from the start to a configuration of the goal's cube
//             (Planner::planDirect), refined "free" (its end moves continuously within the goal cube);
//   sampling  when the direct motions are blocked (a start configuration among obstacles): RRT-Connect over the
//             roadmap's configurations (planSampled), refined "free";
//   ik        the IK baseline's run, when certified, refined "free" into the goal cube;
//   roadmap   the exact layered answer (Planner::plan), or its incumbent once past the options' work budget,
//             refined "free": the stage that makes the portfolio complete.
// The stages' answers carry no min_clearance; the answer kept gets one, within 1 mm.
// It stops after a stage whose best answer costs at most (1 + margin) times the lower bound of every path
// that ends at a roadmap configuration of the goal's cube (the direct stage's cheapest pair before any
// motion was refused). Short of that, a direct answer is given after a short IK run (improving_ik_iterations)
// and a sampled answer at once; the roadmap stage runs only when neither has an answer (measured:
// docs/obstacles.md). A negative margin runs every stage that applies in full (sampling applies only without
// a direct answer). With start and goal in one cube the direct stage is the roadmap query: the bound is then
// unknown (+inf). With max_step only the roadmap stage runs, unrefined: only the roadmap's pairs keep within
// it. Past the deadline: the cheapest answer of the stages run so far, a search stopped at its incumbent
// included (deadline_hit); Timeout only when none has a certified path. Thread-safe (the planner is immutable).
#pragma once

#include <cstdint>
#include <optional>

#include "roadmap/core/deadline.h"
#include "roadmap/pipeline/refined_plan.h"
#include "roadmap/sampling/rrt_connect.h"
#include "roadmap/search/planner.h"

namespace roadmap {

struct PortfolioOptions {
  double margin = 0.05;             // stop when the best answer is within this fraction of the lower bound
                                    // (negative: never; every stage runs in full and the cheapest answer wins)
  uint64_t direct_rejections = 32;  // refused direct motions before the direct stage gives up
  int ik_max_iterations = 500;      // of the IK stage's run
  // The roadmap stage's work, after which it answers its incumbent (a certified path, not proven optimal)
  // once it holds one: motions checked, weights evaluated (counts, not time: the answer stays the same on
  // every machine). 0: no limit.
  uint64_t roadmap_checks = 2048;
  uint64_t roadmap_relaxations = 400000000;
  // The sampling stage (RRT-Connect over the roadmap's configurations) when the direct stage has no answer.
  SamplingOptions sampling;
  // IK's iterations when it tries to improve on a direct answer more than `margin` above the bound.
  int improving_ik_iterations = 100;
};

enum class PortfolioStage { Direct, Sampling, Ik, Roadmap };
const char* stageName(PortfolioStage stage);  // "direct", "sampling", "ik", "roadmap"

struct PortfolioAnswer {
  // status Ok, NoPath (reason, detail) or Timeout (nothing certified in time); cube_path: the roadmap's
  // cube path for the roadmap stage, else the cube of each waypoint's tip; stats: of the searches run.
  PlanResult result;
  RefinedPath path;  // the answer, for status Ok
  PortfolioStage stage = PortfolioStage::Direct;
  double lower_bound = INFINITY;       // see above; +inf when unknown
  std::optional<double> roadmap_cost;  // the exact layered optimum, when the roadmap stage ran and found one
  bool optimal = false;                // the answer is the exact layered optimum, refined (roadmap stage)
  // The deadline passed before every stage had its say (a stage skipped, stopped at its incumbent or
  // refined short): the answer is the best certified path by then (docs/spec.md 12.1).
  bool deadline_hit = false;
  double ms = 0;
  // What each stage that ran spent (for benchmarks; answers do not show it).
  struct StageTime {
    PortfolioStage stage;
    double search_ms = 0, refine_ms = 0;
    double cost = INFINITY;  // of the stage's refined answer; +inf without one
    PlanStats stats;         // of the stage's search (none for ik)
  };
  std::vector<StageTime> stage_times;
};

// validity: the query's checker (Planner::validityOf), shared by every stage; its deadline is the query's.
PortfolioAnswer planPortfolio(const Planner& planner, const PlanQuery& query, const ValidityChecker& validity,
                              const PortfolioOptions& options = PortfolioOptions());
// The same with a checker of its own, bounded by `deadline`.
PortfolioAnswer planPortfolio(const Planner& planner, const PlanQuery& query, Deadline deadline,
                              const PortfolioOptions& options = PortfolioOptions());

}  // namespace roadmap
