// POST /v1/plan/batch (SPEC 10.5): several plan queries in one request, answered in order, each with its
// own answer or error, run in parallel over the shared pool, each admitted like a single query.
#pragma once

#include <cstddef>

#include <nlohmann/json.hpp>

#include "admission.h"
#include "roadmap/engine.h"

namespace roadmap::server {

struct BatchOutcome {
  nlohmann::json body;       // {"results": [...]}
  size_t overloaded = 0;     // queries refused by admission (queue full or wait expired)
};

// `request` is a parsed body {"queries": [...], "options": {...}}; throws RequestError for a malformed
// batch (not an object, no queries, more than max_batch). One bad query never fails the others.
// Thread-safe; blocks while its queries wait for admission.
BatchOutcome runBatch(const Engine& engine, const nlohmann::json& request, size_t max_batch, Admission& admission,
                      ThreadPool& pool);

}  // namespace roadmap::server
