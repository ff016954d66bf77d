// /v1/scenes (docs/spec.md 12.2): obstacle sets uploaded once, prepared at upload, named by plans.
// Errors: scene_not_found, scene_too_large, invalid_scene_name, and the obstacles' own (invalid_field, ...).
#include <chrono>
#include <cstdio>
#include <optional>

#include "endpoints/endpoints.h"
#include "request_fields.h"
#include "roadmap/api/scene_store.h"
#include "roadmap/collision/obstacle_shapes.h"
#include "roadmap/util/clock.h"
#include "sensor_json.h"

namespace roadmap::endpoints {

using nlohmann::json;

namespace {

SceneStore& storeOf(const Context& c) {
  if (!c.scenes)
    throw RequestError(ErrorCode::SceneNotFound, "this engine keeps no scenes: they are uploaded to roadmap-server");
  return *c.scenes;
}

// Each robot has its own scenes: they are in its base frame.
const std::string& spaceOf(const Context& c) { return c.roadmap.record().robot_name; }

void checkName(const std::string& name) {
  // The name is never echoed when it is not valid: it came from the request's path.
  if (!validSceneName(name))
    throw RequestError(ErrorCode::InvalidSceneName,
                       "a scene name is 1 to 64 characters of a-z, 0-9, '_' and '-', starting with a letter or digit");
}

// 64-bit FNV-1a, as 16 hex digits.
std::string digestOf(const std::string& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : bytes) h = (h ^ ch) * 1099511628211ull;
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

json sceneInfo(const Scene& s) {
  return {{"name", s.name},
          {"version", s.version},
          {"digest", s.digest},
          {"created_at", s.created_at},
          {"obstacles", s.obstacles.size()},
          {"points", s.points},
          {"bytes", s.bytes},
          {"prepare_ms", s.prepare_ms}};
}

std::string budgetName(const Context& c) {
  return c.bounds.client.empty() ? "the scene budget" : "the share of the scene budget of client " + c.bounds.client;
}

[[noreturn]] void notFound(const std::string& name) {
  throw RequestError(ErrorCode::SceneNotFound, "no scene named " + name + " (GET /v1/scenes lists them)");
}

// Point k of n chosen is the floor(k * total / n)-th of the clouds' points in order (all when n >= total).
json samplePoints(const Scene& s, size_t n) {
  std::vector<const PointCloud*> clouds;
  size_t total = 0;
  for (const auto& ob : s.obstacles)
    if (const auto* cloud = dynamic_cast<const PointCloud*>(ob.get())) {
      clouds.push_back(cloud);
      total += cloud->points().size();
    }
  const size_t take = std::min(n, total);
  json out = json::array();
  size_t cloud = 0, before = 0;  // points of the clouds before `cloud`
  for (size_t k = 0; k < take; ++k) {
    const size_t i = static_cast<size_t>(static_cast<unsigned __int128>(k) * total / take);
    while (i >= before + clouds[cloud]->points().size()) before += clouds[cloud++]->points().size();
    const Eigen::Vector3d& p = clouds[cloud]->points()[i - before];
    out.push_back({p.x(), p.y(), p.z()});
  }
  return out;
}

}  // namespace

json sceneRef(const Scene& s) { return {{"name", s.name}, {"version", s.version}, {"digest", s.digest}}; }

std::shared_ptr<const Scene> attachScene(const Context& c, QueryRequest& q) {
  if (q.scene.empty()) return nullptr;
  std::shared_ptr<const Scene> s = storeOf(c).get(spaceOf(c), c.bounds.client, q.scene);
  if (!s) notFound(q.scene);
  ObstacleList all = s->obstacles;  // the scene's first, then the query's own
  all.insert(all.end(), q.obstacles.begin(), q.obstacles.end());
  q.obstacles = std::move(all);
  return s;
}

json putScene(const Context& c, const std::string& name, const json& body, const std::string* raw) {
  SceneStore& store = storeOf(c);
  checkName(name);
  const auto t0 = std::chrono::steady_clock::now();
  const SceneLimits& limits = store.limits();
  // A sensor's scene: its cloud first, then any obstacles beside it (docs/http.md).
  const bool sensor = isSensorScene(body);
  if (raw && !sensor)
    invalid(ErrorCode::MissingField, "a raw body needs a depth_image or pcd in the Scene-Source header");
  std::optional<DecodedCloud> cloud;
  std::string digest_input;
  if (sensor) {
    try {
      cloud = sensorCloud(body, raw, limits, &digest_input);
    } catch (const RequestError& e) {
      if (e.code != ErrorCode::TooManyPoints) throw;
      throw RequestError(ErrorCode::SceneTooLarge, std::string("the scene is too large: ") + e.what());
    }
  } else {
    expectObject(body, "", {"obstacles"});
  }
  static const json kNone = json::array();
  const json* obstacles_field = field(body, "obstacles");
  if (!sensor && !obstacles_field) requireField(body, "", "obstacles");
  const json& obstacles = obstacles_field ? *obstacles_field : kNone;
  if (!obstacles.is_array()) invalid("obstacles must be an array");
  if (!sensor) digest_input = obstacles.dump();
  Scene scene;
  scene.space = spaceOf(c);
  scene.client = c.bounds.client;
  scene.name = name;
  try {
    // Prepared for any arm radius: the fields' voxels are chosen for radius 0 (docs/obstacles.md). An upload
    // may take the longest query deadline, from its arrival.
    const Deadline deadline = c.bounds.after(c.limits.max_timeout_ms);
    scene.obstacles =
        parseObstacles(&obstacles, limits.max_obstacles, limits.max_points,
                       fieldOptionsFor(c.roadmap, c.limits, 0.0, deadline, c.pool), cloud ? &*cloud : nullptr);
  } catch (const RequestError& e) {
    if (e.code != ErrorCode::TooManyObstacles && e.code != ErrorCode::TooManyPoints) throw;
    throw RequestError(ErrorCode::SceneTooLarge, std::string("the scene is too large: ") + e.what());
  }
  for (const auto& ob : scene.obstacles)
    if (const auto* cloud = dynamic_cast<const PointCloud*>(ob.get())) scene.points += cloud->points().size();
  scene.bytes = obstacleBytes(scene.obstacles);
  const SceneShare share = store.share(c.bounds.client);
  if (scene.bytes > share.bytes)
    throw RequestError(ErrorCode::SceneTooLarge, "the scene needs " + std::to_string(scene.bytes) +
                                                     " bytes prepared, " + budgetName(c) + " is " +
                                                     std::to_string(share.bytes));
  scene.digest = digestOf(digest_input);
  scene.created_at = utcNow();
  scene.prepare_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  bool replaced = false;
  std::shared_ptr<const Scene> stored = store.put(std::move(scene), &replaced);
  if (!stored) throw RequestError(ErrorCode::Forbidden, "this client has no share of the scene budget");
  json out = sceneInfo(*stored);
  out["replaced"] = replaced;
  return out;
}

json getScene(const Context& c, const std::string& name, size_t sample_points) {
  checkName(name);
  std::shared_ptr<const Scene> s = storeOf(c).get(spaceOf(c), c.bounds.client, name);
  if (!s) notFound(name);
  json out = sceneInfo(*s);
  if (sample_points > 0) out["sample"] = samplePoints(*s, sample_points);
  return out;
}

json listScenes(const Context& c) {
  SceneStore& store = storeOf(c);
  json list = json::array();
  for (const auto& s : store.list(spaceOf(c), c.bounds.client)) list.push_back(sceneInfo(*s));
  return {{"scenes", list},
          {"bytes", store.bytes(c.bounds.client)},
          {"budget_bytes", store.share(c.bounds.client).bytes},
          {"max_points", store.limits().max_points},
          {"dropped", store.dropped(c.bounds.client)}};
}

json deleteScene(const Context& c, const std::string& name) {
  SceneStore& store = storeOf(c);
  checkName(name);
  std::shared_ptr<const Scene> s = store.remove(spaceOf(c), c.bounds.client, name);
  if (!s) notFound(name);
  return {{"deleted", sceneRef(*s)}};
}

}  // namespace roadmap::endpoints
