// The engine's endpoints, one unit each (plan.cpp, ik.cpp, fk.cpp, roadmap.cpp, batch.cpp, reach.cpp), each of
// them parse -> run -> render: the run step does all computing, the render step only formats.
// The Engine is a table over these (engine.cpp). Private to the api layer; thread-safe.
#pragma once

#include <optional>

#include <nlohmann/json.hpp>

#include "roadmap/api/engine.h"
#include "roadmap/api/scene_store.h"
#include "roadmap/api/trajectory_json.h"
#include "roadmap/pipeline/portfolio_plan.h"
#include "roadmap/pipeline/refined_plan.h"

namespace roadmap::endpoints {

// What an endpoint answers from: the engine's roadmap, planner, limits and pool.
struct Context {
  const Roadmap& roadmap;
  const Planner& planner;
  const EngineLimits& limits;
  ThreadPool* pool;
  SceneStore* scenes;    // nullptr: no scenes (roadmap-query)
  RequestBounds bounds;  // the request's arrival and the caller's bounds
};

// Everything the plan endpoint computed for one request: its render step's input.
struct PlanRun {
  QueryRequest request;
  PlanResult result;
  std::optional<RefinedPath> refined;  // of an Ok answer (docs/spec.md 10.2)
  Path answered;                       // the refined path when there is one, else the exact layered answer
  std::optional<ComputedTrajectory> trajectory;
  std::optional<PortfolioAnswer> portfolio;  // the default mode "auto": the portfolio's answer
  std::shared_ptr<const Scene> scene;        // the scene the request named, held for the whole query
  // The deadline cut the answer short (docs/spec.md 12.1): the search stopped at its incumbent, a stage of the
  // default answer did not run or finish, or the refinement stopped early.
  bool deadline_hit = false;
};
// The end of the plan endpoint's run step, after search and refinement: the answered path and, when the
// request asks for it, its trajectory (throws as computeTrajectory).
PlanRun finishPlanRun(QueryRequest request, PlanResult result, std::optional<RefinedPath> refined,
                      const Roadmap& roadmap, Deadline deadline, TrajectoryPointBudget* budget = nullptr);
// The plan endpoint's render step: formats only.
nlohmann::json renderPlan(const PlanRun& run, const Roadmap& roadmap);

// Each throws RequestError for a request it cannot answer, and lets StoreDamaged through.
nlohmann::json plan(const Context& c, const nlohmann::json& request);
nlohmann::json ik(const Context& c, const nlohmann::json& request);
nlohmann::json fk(const Context& c, const nlohmann::json& request);
nlohmann::json roadmapInfo(const Context& c, const nlohmann::json& ignored);
nlohmann::json reach(const Context& c, const nlohmann::json& request);
// Scenes (scenes.cpp). attachScene puts the named scene's obstacles before the query's own and returns the
// scene (nullptr when the request names none); throws scene_not_found.
std::shared_ptr<const Scene> attachScene(const Context& c, QueryRequest& q);
nlohmann::json sceneRef(const Scene& s);  // {"name", "version", "digest"}, as answers name their scene
// `raw`: a raw body's bytes, the data of the sensor source `body` describes (docs/http.md); nullptr: none.
nlohmann::json putScene(const Context& c, const std::string& name, const nlohmann::json& body,
                        const std::string* raw = nullptr);
nlohmann::json getScene(const Context& c, const std::string& name, size_t sample_points = 0);
nlohmann::json listScenes(const Context& c);
nlohmann::json deleteScene(const Context& c, const std::string& name);
// Throws RequestError for a malformed batch only; each query's error is its own result.
BatchOutcome batch(const Context& c, const nlohmann::json& request, QuerySlots& slots);

}  // namespace roadmap::endpoints
