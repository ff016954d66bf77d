// Answers as JSON: the one rendering of each result type (private to the api layer).
// Pure functions; thread-safe.
#pragma once

#include <nlohmann/json.hpp>

#include "roadmap/ik_baseline.h"
#include "roadmap/planner.h"
#include "roadmap/refined_plan.h"
#include "roadmap/reader.h"
#include "roadmap/request.h"

namespace roadmap {

// refined: the refinement of an Ok answer (SPEC 10.2); it replaces the path, cost and min_clearance.
// deadline: for the trajectory step, when the request asks for one.
nlohmann::json planAnswer(const PlanResult& result, const QueryRequest& request, const Roadmap& roadmap,
                          const RefinedPath* refined, Deadline deadline);
nlohmann::json ikAnswer(const IkResult& result, const QueryRequest& request, const Roadmap& roadmap, Deadline deadline);
nlohmann::json fkAnswer(const ConfigSpec& config, const Roadmap& roadmap);
nlohmann::json roadmapAnswer(const RoadmapRecord& record);

}  // namespace roadmap
