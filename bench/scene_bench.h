// roadmap-bench --scene FILE: one scene uploaded once into an in-process engine, and plans between seeded
// free starts and goals on it, in the default mode and in "none", beside the OMPL peer on the same cases
// with the same certified motion check.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

#include <nlohmann/json.hpp>

#include "cases.h"
#include "roadmap/api/engine.h"

namespace roadmap::bench {

struct SceneBenchOptions {
  size_t cases = 100;
  uint64_t seed = 1;
  double timeout_ms = 0;  // the plans' options.timeout_ms; 0: the engine's default
  size_t first_case = 0;  // run only the cases from this index on (the same draws)
  double profile_ms = 0;  // > 0: default answers slower than this run again in process, each stage timed
  // Runs the peer on a case into its record (peer_s, peer_status, peer_cost); empty: no peer.
  std::function<void(const BenchCase&, const ObstacleList&, nlohmann::json&)> peer;
};

// The cases: a start drawn uniformly among the roadmap's configurations, again while it is not free in the
// scene (its exact clearance above 0, the check of every start); the goal point the tip of another such
// configuration whose tip lies in another cube. Returns the figures of both modes and the peer's.
nlohmann::json runSceneSet(const Planner& planner, std::shared_ptr<const Roadmap> roadmap, ThreadPool* pool,
                           const EngineLimits& limits, const nlohmann::json& body, const SceneBenchOptions& opt);

}  // namespace roadmap::bench
