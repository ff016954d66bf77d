#include "batch.h"

#include <atomic>
#include <cstdio>
#include <string>
#include <vector>

namespace roadmap::server {

using nlohmann::json;

namespace {

[[noreturn]] void badBatch(ErrorCode code, const std::string& message) { throw RequestError(code, message); }

// The query with the batch's options as defaults under its own.
json withDefaults(const json& query, const json& defaults) {
  if (!query.is_object()) throw RequestError(ErrorCode::InvalidField, std::string("a query must be an object, got ") + query.type_name());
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

}  // namespace

BatchOutcome runBatch(const Engine& engine, const json& request, size_t max_batch, Admission& admission,
                      ThreadPool& pool) {
  for (const auto& item : request.items())
    if (item.key() != "queries" && item.key() != "options") badBatch(ErrorCode::UnknownField, "unknown field " + item.key());
  auto q = request.find("queries");
  if (q == request.end()) badBatch(ErrorCode::MissingField, "missing field queries");
  if (!q->is_array() || q->empty()) badBatch(ErrorCode::InvalidField, "queries must be a non-empty array of plan requests");
  if (q->size() > max_batch)
    badBatch(ErrorCode::BatchTooLarge, "queries has " + std::to_string(q->size()) + " entries, at most " +
                                    std::to_string(max_batch) + " are accepted (--max-batch)");
  json defaults = json::object();
  if (auto o = request.find("options"); o != request.end()) {
    if (!o->is_object()) badBatch(ErrorCode::InvalidField, "options must be an object");
    defaults = *o;
  }
  const json& queries = *q;
  std::vector<json> results(queries.size());
  std::atomic<size_t> overloaded{0};
  pool.run(queries.size(), [&](size_t i) {
    const std::string path = "queries[" + std::to_string(i) + "]";
    try {
      json query = withDefaults(queries[i], defaults);
      double waited = 0;
      switch (admission.acquire(&waited)) {
        case Admission::Outcome::admitted: {
          AdmissionSlot slot(&admission);
          results[i] = engine.plan(query);
          return;
        }
        case Admission::Outcome::queue_full:
          ++overloaded;
          results[i] = errorOf(path, ErrorCode::Overloaded, "the wait queue is full; retry later");
          return;
        case Admission::Outcome::wait_expired:
          ++overloaded;
          results[i] = errorOf(path, ErrorCode::Overloaded, "waited " + std::to_string(admission.queueTimeout().count()) +
                                                       " ms in the queue without a free slot; retry later");
          return;
      }
    } catch (const RequestError& e) {
      results[i] = errorOf(path, e.code, e.what());
    } catch (const StoreDamaged& e) {
      results[i] = errorOf(path, ErrorCode::StoreDamaged, e.what());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "roadmap-server: internal error in %s of a batch: %s\n", path.c_str(), e.what());
      results[i] = errorOf(path, ErrorCode::Internal, "internal error; see the server log");
    }
  });
  BatchOutcome out;
  out.body = {{"results", std::move(results)}};
  out.overloaded = overloaded.load();
  return out;
}

}  // namespace roadmap::server
