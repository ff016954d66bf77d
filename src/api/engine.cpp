#include "roadmap/api/engine.h"

#include "endpoints/endpoints.h"

namespace roadmap {

using nlohmann::json;

namespace {

// An endpoint's answer; a store that fails under it is the request's store_damaged error.
template <class Fn>
json guarded(Fn&& fn) {
  try {
    return fn();
  } catch (const StoreDamaged& e) {
    throw RequestError(ErrorCode::StoreDamaged, std::string("the roadmap store is damaged: ") + e.what());
  }
}

}  // namespace

Engine::Engine(std::shared_ptr<const Roadmap> roadmap, ThreadPool* pool, EngineLimits limits,
               std::shared_ptr<SceneStore> scenes)
    : roadmap_(std::move(roadmap)),
      pool_(pool),
      planner_(roadmap_, pool),
      limits_(limits),
      scenes_(std::move(scenes)) {}

endpoints::Context Engine::context(const RequestBounds& bounds) const {
  return {*roadmap_, planner_, limits_, pool_, scenes_.get(), bounds};
}

json Engine::plan(const json& req, const RequestBounds& b) const {
  return guarded([&] { return endpoints::plan(context(b), req); });
}
json Engine::ik(const json& req, const RequestBounds& b) const {
  return guarded([&] { return endpoints::ik(context(b), req); });
}
json Engine::fk(const json& req, const RequestBounds& b) const {
  return guarded([&] { return endpoints::fk(context(b), req); });
}
json Engine::reach(const json& req, const RequestBounds& b) const {
  return guarded([&] { return endpoints::reach(context(b), req); });
}
json Engine::roadmapInfo(const json& req, const RequestBounds& b) const {
  return endpoints::roadmapInfo(context(b), req);
}
json Engine::putScene(const std::string& name, const json& body, const RequestBounds& b, const std::string* raw) const {
  return endpoints::putScene(context(b), name, body, raw);
}
json Engine::getScene(const std::string& name, const RequestBounds& b, size_t sample_points) const {
  return endpoints::getScene(context(b), name, sample_points);
}
json Engine::deleteScene(const std::string& name, const RequestBounds& b) const {
  return endpoints::deleteScene(context(b), name);
}
json Engine::listScenes(const RequestBounds& b) const { return endpoints::listScenes(context(b)); }
BatchOutcome Engine::planBatch(const json& req, QuerySlots& slots, const RequestBounds& b) const {
  return endpoints::batch(context(b), req, slots);
}

}  // namespace roadmap
