// The engine's endpoints, one unit each (plan.cpp, ik.cpp, fk.cpp, roadmap.cpp, batch.cpp, reach.cpp), each of
// them parse -> run -> render: the run step (the pipeline's answerPlan, answerIk) does all computing, the
// render step only formats.
// The Engine is a table over these (engine.cpp). Private to the api layer; thread-safe.
#pragma once

#include <optional>

#include <nlohmann/json.hpp>

#include "roadmap/api/engine.h"
#include "roadmap/api/scene_store.h"
#include "roadmap/api/trajectory_json.h"
#include "roadmap/pipeline/plan_answer.h"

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

// A parsed plan request: what the render step reads back (options, start, goal direction), the pipeline's
// query and options, and the scene it named, held for the whole query.
struct PlanRequest {
  QueryRequest request;  // its obstacles moved into `query`
  PlanQuery query;
  AnswerOptions options;
  std::shared_ptr<const Scene> scene;
};
// The plan endpoint's render step: formats only. Throws the answer's RequestError (deadline_exceeded;
// too_many_points and deadline_exceeded of its trajectory); cancelled: the caller stopped the deadline.
nlohmann::json renderPlan(const PlanAnswer& answer, const PlanRequest& request, const Roadmap& roadmap,
                          bool cancelled = false);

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
