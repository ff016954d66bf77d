// The endpoints' requests as the server reads them: parseRequestBody, then the Engine method over a
// tiny roadmap. The first byte names the endpoint ('p' plan, 'i' ik, 'f' fk, 'r' reach, 'b' batch,
// 's' a scene upload, then a plan naming it, its listing and its deletion; any other byte: its value
// modulo 6), the rest is the body. The limits keep one query within milliseconds. A RequestError is an
// answer; any other exception, and a batch query that failed inside, is a finding.
// max_len: 4096
#include <functional>

#include "fuzz_support.h"
#include "roadmap/api/engine.h"

namespace {

using namespace roadmap;
using nlohmann::json;

const Engine& tinyEngine() {
  static const Engine* engine = [] {
    std::string store;
    fuzz::tinyStore(6, 0.05, &store);
    OpenOptions open;
    open.threads = 1;
    static ThreadPool pool(1);
    EngineLimits limits;
    limits.max_obstacles = 8;
    limits.max_points = 256;
    limits.field_max_bytes = size_t{1} << 20;
    limits.default_timeout_ms = 20;
    limits.max_timeout_ms = 20;
    limits.ik_max_iterations = 50;
    limits.max_trajectory_points = 200;
    limits.max_batch = 4;
    limits.max_batch_ms = 50;
    limits.max_batch_points = 400;
    SceneLimits scenes;
    scenes.max_points = 256;
    scenes.max_obstacles = 8;
    scenes.budget_bytes = size_t{4} << 20;
    scenes.max_scenes = 4;
    return new Engine(Roadmap::openNewest(store, open), &pool, limits, std::make_shared<SceneStore>(scenes));
  }();
  return *engine;
}

void scene(const Engine& e, const json& body) {
  e.putScene("fuzz", body);
  json plan = {{"start", {{"id", 0}}}, {"goal", {{"id", 1}}}, {"scene", "fuzz"}};
  try {
    e.plan(plan);
  } catch (const RequestError&) {}
  e.getScene("fuzz");
  e.listScenes();
  e.deleteScene("fuzz");
}

void run(const Engine& e, uint8_t selector, const json& body) {
  const std::string names = "pifrbs";
  size_t which = names.find(static_cast<char>(selector));
  if (which == std::string::npos) which = selector % names.size();
  auto batch = [&] {
    AlwaysAdmitted slots;
    BatchOutcome out = e.planBatch(body, slots);
    if (!out.internal_errors.empty()) fuzz::finding(out.internal_errors.front());
  };
  const std::function<void()> calls[] = {
      [&] { e.plan(body); },  [&] { e.ik(body); }, [&] { e.fk(body); }, [&] { e.reach(body); }, batch,
      [&] { scene(e, body); }};
  calls[which]();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const Engine& e = tinyEngine();
  if (size == 0) return 0;
  try {
    json body =
        parseRequestBody(std::string(reinterpret_cast<const char*>(data) + 1, size - 1), e.limits().max_json_depth);
    run(e, data[0], body);
  } catch (const RequestError&) {
  } catch (const std::exception& e) {
    fuzz::finding(std::string("not a RequestError: ") + e.what());
  }
  // A scene left by a refused step must not change what the next input meets.
  try {
    e.deleteScene("fuzz");
  } catch (const RequestError&) {}
  return 0;
}
