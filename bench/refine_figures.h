// Path-quality figures of the refinement: per refine mode, the cost ratio to the
// exact layered answer, the share of cases at or below the IK baseline's cost, motions rejected
// and the refinement time.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "roadmap/ik/ik_baseline.h"
#include "roadmap/refine/refine.h"
#include "roadmap/search/planner.h"

namespace roadmap::bench {

struct RefineBenchOptions {
  std::vector<std::string> solvers{"newton"};
};

// Refines one answered case in both modes with each solver; the record of the case.
nlohmann::json refineCase(const Planner& planner, const PlanQuery& query, const PlanResult& answer, const IkResult* ik,
                          const RefineBenchOptions& options);
// Summary over the per-case records of a set.
nlohmann::json refineSummary(const nlohmann::json& per_case, const RefineBenchOptions& options);

}  // namespace roadmap::bench
