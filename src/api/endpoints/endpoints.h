// The engine's endpoints, one unit each (plan.cpp, ik.cpp, fk.cpp, roadmap.cpp, batch.cpp), each of
// them parse -> run -> render: the run step does all computing, the render step only formats.
// The Engine is a table over these (engine.cpp). Private to the api layer; thread-safe.
#pragma once

#include <nlohmann/json.hpp>

#include "roadmap/engine.h"

namespace roadmap::endpoints {

// What an endpoint answers from: the engine's roadmap, planner, limits and pool.
struct Context {
  const Roadmap& roadmap;
  const Planner& planner;
  const EngineLimits& limits;
  ThreadPool* pool;
};

// Each throws RequestError for a request it cannot answer, and lets StoreDamaged through.
nlohmann::json plan(const Context& c, const nlohmann::json& request);
nlohmann::json ik(const Context& c, const nlohmann::json& request);
nlohmann::json fk(const Context& c, const nlohmann::json& request);
nlohmann::json roadmapInfo(const Context& c, const nlohmann::json& ignored);
// Throws RequestError for a malformed batch only; each query's error is its own result.
BatchOutcome batch(const Context& c, const nlohmann::json& request, QuerySlots& slots);

}  // namespace roadmap::endpoints
