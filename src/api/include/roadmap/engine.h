// The query engine: JSON requests in, JSON answers out, for one mapped roadmap.
// Used as is by roadmap-server (over HTTP) and roadmap-query (stdin/stdout), so
// both answer byte-identically. It knows nothing of HTTP: failures are RequestError
// with an ErrorCode. Immutable after construction; thread-safe.
#pragma once

#include <memory>

#include <nlohmann/json.hpp>

#include "roadmap/error.h"
#include "roadmap/planner.h"
#include "roadmap/reader.h"
#include "roadmap/request.h"
#include "roadmap/thread_pool.h"

namespace roadmap {

class Engine {
 public:
  Engine(std::shared_ptr<const Roadmap> roadmap, ThreadPool* pool, EngineLimits limits);

  // One per endpoint, all of one signature (the server's route table points at them). Each
  // parses (request.h), runs the planner and renders the answer (answer.cpp); each throws
  // RequestError for a request it cannot answer (the message names the field).
  nlohmann::json plan(const nlohmann::json& request) const;
  nlohmann::json ik(const nlohmann::json& request) const;
  nlohmann::json fk(const nlohmann::json& request) const;
  nlohmann::json roadmapInfo(const nlohmann::json& ignored = nullptr) const;

  const Roadmap& roadmap() const { return *roadmap_; }
  const EngineLimits& limits() const { return limits_; }

 private:
  std::shared_ptr<const Roadmap> roadmap_;
  Planner planner_;
  EngineLimits limits_;
};

}  // namespace roadmap
