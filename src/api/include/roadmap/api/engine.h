// The query engine: JSON requests in, JSON answers out, for one mapped roadmap.
// Used as is by roadmap-server (over HTTP) and roadmap-query (stdin/stdout), so
// both answer byte-identically. It knows nothing of HTTP: failures are RequestError
// with an ErrorCode. Immutable after construction; thread-safe.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "roadmap/api/error.h"
#include "roadmap/api/request.h"
#include "roadmap/api/request_bounds.h"
#include "roadmap/api/scene_store.h"
#include "roadmap/search/planner.h"
#include "roadmap/store/reader.h"
#include "roadmap/util/thread_pool.h"

namespace roadmap {

namespace endpoints {
struct Context;
}

// Admission of the queries of a batch, as the caller runs it: the server admits each query like a
// single one (server admission), roadmap-query admits every query at once. Thread-safe.
class QuerySlots {
 public:
  virtual ~QuerySlots() = default;
  // Blocks until the query may run (nullopt; the caller then owns a slot and calls release()), or
  // refuses it: the message of its "overloaded" error. A waiting query gives up once `bound` expires
  // (the batch's total time, or its client gone): also a refusal.
  virtual std::optional<std::string> acquire(const Deadline& bound) = 0;
  virtual void release() = 0;
};

// Every query admitted at once.
class AlwaysAdmitted final : public QuerySlots {
 public:
  std::optional<std::string> acquire(const Deadline&) override { return std::nullopt; }
  void release() override {}
};

struct BatchOutcome {
  nlohmann::json body;                       // {"results": [...]}
  size_t overloaded = 0;                     // queries the slots refused
  std::vector<std::string> internal_errors;  // for the log: "queries[i] of a batch: what"
};

class Engine {
 public:
  // `scenes` may be shared by engines (a reload keeps the uploaded scenes); nullptr: no scenes.
  Engine(std::shared_ptr<const Roadmap> roadmap, ThreadPool* pool, EngineLimits limits,
         std::shared_ptr<SceneStore> scenes = nullptr);

  // One per endpoint, all of one signature (the server's route table points at them), each a row over
  // its unit in src/api/endpoints/ (parse, run, render). Each throws RequestError for a request it
  // cannot answer (the message names the field), store_damaged when the store fails under it, and
  // deadline_exceeded once `bounds` (the request's arrival plus its timeout, the caller's outer bound)
  // expire before an answer exists; parsing spends from the same deadline.
  nlohmann::json plan(const nlohmann::json& request, const RequestBounds& bounds = {}) const;
  nlohmann::json ik(const nlohmann::json& request, const RequestBounds& bounds = {}) const;
  nlohmann::json fk(const nlohmann::json& request, const RequestBounds& bounds = {}) const;
  nlohmann::json roadmapInfo(const nlohmann::json& ignored = nullptr, const RequestBounds& bounds = {}) const;
  // POST /v1/reach (docs/spec.md 12.4): the tip directions of the configurations of a point's cube.
  nlohmann::json reach(const nlohmann::json& request, const RequestBounds& bounds = {}) const;
  // POST /v1/plan/batch (docs/spec.md 10.5): `request` is {"queries": [...], "options": {...}}; throws
  // RequestError for a malformed batch (no queries, more than limits().max_batch). One bad query never
  // fails the others. Each query is admitted through `slots`; blocks while they wait. The batch as a
  // whole ends within limits().max_batch_ms of its arrival (and bounds.outer): the queries not done by
  // then answer deadline_exceeded; its trajectories hold at most limits().max_batch_points together.
  BatchOutcome planBatch(const nlohmann::json& request, QuerySlots& slots, const RequestBounds& bounds = {}) const;
  // /v1/scenes (docs/spec.md 12.2). `name` comes from the path; each throws RequestError
  // (invalid_scene_name, scene_not_found, scene_too_large, the obstacles' errors).
  // `raw`: the bytes of a raw body (a sensor's data; `body` is then its metadata); nullptr: a JSON body.
  nlohmann::json putScene(const std::string& name, const nlohmann::json& body, const RequestBounds& bounds = {},
                          const std::string* raw = nullptr) const;
  // `sample_points` > 0: also at most that many of the scene's cloud points, evenly chosen ("sample").
  nlohmann::json getScene(const std::string& name, const RequestBounds& bounds = {}, size_t sample_points = 0) const;
  nlohmann::json deleteScene(const std::string& name, const RequestBounds& bounds = {}) const;
  nlohmann::json listScenes(const RequestBounds& bounds = {}) const;

  const Roadmap& roadmap() const { return *roadmap_; }
  const EngineLimits& limits() const { return limits_; }

 private:
  std::shared_ptr<const Roadmap> roadmap_;
  ThreadPool* pool_;
  Planner planner_;
  EngineLimits limits_;
  std::shared_ptr<SceneStore> scenes_;

  endpoints::Context context(const RequestBounds& bounds) const;  // what every endpoint answers from
};

}  // namespace roadmap
