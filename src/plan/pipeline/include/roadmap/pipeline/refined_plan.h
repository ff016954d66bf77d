// A plan answer with the refinement of docs/spec.md 10.2 applied: the one function the engine and the
// benchmark both call. Thread-safe (the planner is immutable, refinement keeps no shared state).
#pragma once

#include <optional>
#include <vector>

#include "roadmap/refine/refine.h"
#include "roadmap/search/planner.h"

namespace roadmap {

struct RefinedPath {
  std::vector<ArmLengths> waypoints;
  std::vector<std::optional<uint32_t>> ids;  // the roadmap sample of a waypoint, nullopt for a new configuration
  double cost = 0;                           // of `waypoints`, in the query's metric
  double roadmap_cost = 0;                   // the exact layered answer's cost
  double refine_ms = 0;
  double min_clearance = INFINITY;  // certified along `waypoints`; +inf without obstacles
  bool improved = false;
  int motions_rejected = 0;
};

// Precondition: answer.status == Ok for this query, answer.path a certified motion from the start whose
// cube_path ends at the goal's cube. mode None returns the answer's own path. solver: as
// RefineRequest::solver (nullptr: the product's). ik_seed: with mode Free, the IK baseline's run is one
// more seed.
// validity: the query's checker (Planner::validityOf), whose deadline bounds the refinement.
RefinedPath refineAnswer(const Planner& planner, const PlanQuery& query, const PlanResult& answer, RefineMode mode,
                         const ValidityChecker& validity, PathSolverFn solver = nullptr, bool ik_seed = true);
// The same with a checker of its own, bounded by `deadline`.
RefinedPath refineAnswer(const Planner& planner, const PlanQuery& query, const PlanResult& answer, RefineMode mode,
                         Deadline deadline, PathSolverFn solver = nullptr, bool ik_seed = true);

}  // namespace roadmap
