// The query engine: JSON requests in, JSON answers out, for one mapped roadmap.
// Used as is by roadmap-server (over HTTP) and roadmap-query (stdin/stdout), so
// both answer byte-identically. Immutable after construction; thread-safe.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "roadmap/ik_baseline.h"
#include "roadmap/planner.h"
#include "roadmap/reader.h"
#include "roadmap/thread_pool.h"

namespace roadmap {

// An error answer {"error": {"code", "message"}} with its HTTP status. Codes: docs/http.md.
struct ApiError : std::runtime_error {
  ApiError(int status, std::string code, const std::string& message)
      : std::runtime_error(message), status(status), code(std::move(code)) {}
  int status;
  std::string code;
};
nlohmann::json errorBody(const std::string& code, const std::string& message);

struct EngineLimits {
  size_t max_obstacles = 64;
  int max_json_depth = 32;
  double default_timeout_ms = 10000;
  double max_timeout_ms = 60000;
  int ik_max_iterations = 500;
  size_t max_trajectory_points = 10000;  // points of one answer's trajectory
};

// Parses a request body without exceptions: malformed JSON or nesting deeper than
// max_depth become ApiError 400.
nlohmann::json parseRequestBody(const std::string& body, int max_depth);

class Engine {
 public:
  Engine(std::shared_ptr<const Roadmap> roadmap, ThreadPool* pool, EngineLimits limits);

  // Each throws ApiError for a request it cannot answer (the message names the field).
  nlohmann::json plan(const nlohmann::json& request) const;
  nlohmann::json ik(const nlohmann::json& request) const;
  nlohmann::json fk(const nlohmann::json& request) const;
  nlohmann::json roadmapInfo() const;

  const Roadmap& roadmap() const { return *roadmap_; }
  const Planner& planner() const { return planner_; }
  const EngineLimits& limits() const { return limits_; }

 private:
  std::shared_ptr<const Roadmap> roadmap_;
  Planner planner_;
  EngineLimits limits_;
};

}  // namespace roadmap
