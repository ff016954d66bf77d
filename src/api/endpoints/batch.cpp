// POST /v1/plan/batch (docs/spec.md 10.5): several plan queries in one request, answered in order, each
// with its own answer or error, run in parallel over the engine's pool, each admitted through the caller's
// QuerySlots like a single query. Errors of the batch as a whole: unknown_field, missing_field,
// invalid_field, batch_too_large; of one query: its plan error, overloaded, store_damaged, internal,
// deadline_exceeded past the batch's total time (--max-batch-ms), too_many_points past its trajectory
// point budget (--max-batch-points).
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "endpoints/endpoints.h"

namespace roadmap::endpoints {

using nlohmann::json;

namespace {

[[noreturn]] void badBatch(ErrorCode code, const std::string& message) { throw RequestError(code, message); }

// The query with the batch's options as defaults under its own.
json withDefaults(const json& query, const json& defaults) {
  if (!query.is_object())
    throw RequestError(ErrorCode::InvalidField, std::string("a query must be an object, got ") + query.type_name());
  json merged = query;
  if (defaults.empty()) return merged;
  json options = defaults;
  if (auto it = query.find("options"); it != query.end()) {
    if (!it->is_object()) throw RequestError(ErrorCode::InvalidField, "options must be an object");
    for (const auto& item : it->items()) options[item.key()] = item.value();
  }
  merged["options"] = options;
  return merged;
}

json errorOf(const std::string& path, ErrorCode code, const std::string& message) {
  return errorBody(code, path + ": " + message);
}

// Releases an admitted query's slot when it is done.
struct Admitted {
  QuerySlots& slots;
  ~Admitted() { slots.release(); }
};

}  // namespace

BatchOutcome batch(const Context& c, const json& request, QuerySlots& slots) {
  for (const auto& item : request.items())
    if (item.key() != "queries" && item.key() != "options")
      badBatch(ErrorCode::UnknownField, "unknown field " + item.key());
  auto q = request.find("queries");
  if (q == request.end()) badBatch(ErrorCode::MissingField, "missing field queries");
  if (!q->is_array() || q->empty())
    badBatch(ErrorCode::InvalidField, "queries must be a non-empty array of plan requests");
  const size_t max_batch = c.limits.max_batch;
  if (q->size() > max_batch)
    badBatch(ErrorCode::BatchTooLarge, "queries has " + std::to_string(q->size()) + " entries, at most " +
                                           std::to_string(max_batch) + " are accepted (--max-batch)");
  json defaults = json::object();
  if (auto o = request.find("options"); o != request.end()) {
    if (!o->is_object()) badBatch(ErrorCode::InvalidField, "options must be an object");
    defaults = *o;
  }
  const json& queries = *q;
  // Bounds of the batch as a whole (docs/spec.md 10.5): its time, queue waits included, and the points of
  // all its trajectories, so that a batch never outlives the proxy in front nor holds an answer of
  // hundreds of megabytes.
  const Deadline bound = c.bounds.after(c.limits.max_batch_ms);
  const std::string over_time =
      "the batch ran past its total time of " + json(c.limits.max_batch_ms).dump() + " ms (--max-batch-ms)";
  auto late = [&] { return bound.cancelled() ? std::string("the client closed its connection") : over_time; };
  TrajectoryPointBudget points(c.limits.max_batch_points);
  std::vector<json> results(queries.size());
  std::vector<std::string> internal(queries.size());
  std::atomic<size_t> overloaded{0};
  auto one = [&](size_t i) {
    const std::string path = "queries[" + std::to_string(i) + "]";
    try {
      json query = withDefaults(queries[i], defaults);
      if (bound.expired()) throw RequestError(ErrorCode::DeadlineExceeded, late() + "; not run");
      if (std::optional<std::string> refusal = slots.acquire(bound)) {
        if (bound.expired()) throw RequestError(ErrorCode::DeadlineExceeded, late() + " while it waited for a slot");
        ++overloaded;
        results[i] = errorOf(path, ErrorCode::Overloaded, *refusal);
        return;
      }
      Admitted slot{slots};
      Context within = c;  // the query's own deadline counts from its admission, within the batch's
      within.bounds.arrived = Deadline::Clock::now();
      within.bounds.outer = bound;
      within.bounds.trajectory_points = &points;
      results[i] = plan(within, query);
    } catch (const RequestError& e) {
      const bool batch_late = e.code == ErrorCode::DeadlineExceeded && bound.expired() && !bound.cancelled() &&
                              std::string(e.what()).rfind(late(), 0) != 0;
      results[i] = errorOf(path, e.code, batch_late ? late() + ": " + e.what() : std::string(e.what()));
    } catch (const StoreDamaged& e) {
      results[i] = errorOf(path, ErrorCode::StoreDamaged, e.what());
    } catch (const std::exception& e) {
      internal[i] = path + " of a batch: " + e.what();
      results[i] = errorOf(path, ErrorCode::Internal, "internal error; see the server log");
    }
  };
  if (c.pool)
    c.pool->run(queries.size(), one);
  else
    for (size_t i = 0; i < queries.size(); ++i) one(i);
  BatchOutcome out;
  out.body = {{"results", std::move(results)}};
  out.overloaded = overloaded.load();
  for (std::string& e : internal)
    if (!e.empty()) out.internal_errors.push_back(std::move(e));
  return out;
}

}  // namespace roadmap::endpoints
