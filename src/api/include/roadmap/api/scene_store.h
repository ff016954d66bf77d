// Scenes uploaded once and named by many plans (docs/spec.md 12.2): obstacle sets parsed and prepared
// (k-d trees, distance fields) at upload, kept within a byte budget, least recently used dropped first.
// Thread-safe; a Scene is immutable and stays valid while a query holds it, even after it is replaced,
// deleted or dropped.
#pragma once

#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "roadmap/collision/obstacles.h"

namespace roadmap {

struct SceneLimits {
  size_t max_points = 1000000;                // cloud points of one scene, all its "points" obstacles together
  size_t max_obstacles = 4096;                // obstacles of one scene
  size_t budget_bytes = size_t{1} << 30;      // all scenes together, as obstacleBytes() counts them
  size_t max_scenes = 1024;                   // scenes kept at once; at least 1
  size_t max_depth_pixels = size_t{1} << 22;  // pixels of a depth image, points a PCD file declares
};

// What one client's scenes may hold together.
struct SceneShare {
  size_t bytes = 0;
  size_t scenes = 0;
};

struct Scene {
  std::string space;   // whose scene it is: a robot's name (each robot has its own scenes)
  std::string client;  // who uploaded it (access control, docs/http.md); "" without access control
  std::string name;
  uint64_t version = 0;    // the store's sequence number of the upload; a new upload of a name is a new version
  std::string digest;      // 16 hex digits over the obstacles' JSON as the server writes it again
  std::string created_at;  // UTC, ISO 8601
  ObstacleList obstacles;
  size_t points = 0;      // cloud points after any downsampling
  size_t bytes = 0;       // obstacleBytes(obstacles): the points, trees and distance fields held
  double prepare_ms = 0;  // parsing and preparing the obstacles
};

// A scene name: 1 to 64 of [a-z0-9_-], starting with a letter or digit (names appear in URLs).
bool validSceneName(const std::string& name);

class SceneStore {
 public:
  explicit SceneStore(SceneLimits limits) : limits_(limits) {}

  // Adds the scene or replaces the one of that space, client and name, with the next version, then drops
  // the least recently used other scenes of the same client until its share holds. nullptr (nothing
  // stored) when the client has no share.
  // Precondition: scene.bytes <= share(scene.client).bytes.
  // `replaced` (if given): whether a scene of that space, client and name was there, decided under the lock.
  std::shared_ptr<const Scene> put(Scene scene, bool* replaced = nullptr);
  // The scene, marked used; nullptr when the client has none of that name in `space`.
  std::shared_ptr<const Scene> get(const std::string& space, const std::string& client, const std::string& name);
  // Every scene of the client in `space`, by name, without marking them used.
  std::vector<std::shared_ptr<const Scene>> list(const std::string& space, const std::string& client) const;
  // The scene removed; nullptr when there was none.
  std::shared_ptr<const Scene> remove(const std::string& space, const std::string& client, const std::string& name);

  // From now on each of `clients` has an equal share of the budget (bytes and count, rounded down) and
  // every other client none: their scenes are dropped. Until called, every client shares the whole budget.
  // Precondition: clients.size() <= limits().max_scenes.
  void divideAmong(const std::vector<std::string>& clients);
  SceneShare share(const std::string& client) const;

  // Of all spaces and clients together.
  size_t bytes() const;
  uint64_t dropped() const;  // scenes dropped to keep the budget, since start
  // Of one client's scenes (all of them until divideAmong is called).
  size_t bytes(const std::string& client) const;
  uint64_t dropped(const std::string& client) const;
  const SceneLimits& limits() const { return limits_; }

 private:
  struct Entry {
    std::shared_ptr<const Scene> scene;
    std::list<std::string>::iterator lru;  // position in its account's lru, most recent first
  };
  // One client's scenes (every scene, in one account, until divideAmong is called).
  struct Account {
    SceneShare share;
    std::list<std::string> lru;  // keys
    size_t bytes = 0;
    uint64_t dropped = 0;
  };
  const SceneLimits limits_;
  mutable std::mutex mu_;
  std::unordered_map<std::string, Entry> scenes_;  // by key(space, client, name)
  std::unordered_map<std::string, Account> accounts_;
  bool divided_ = false;
  size_t bytes_ = 0;
  uint64_t next_version_ = 1;
  uint64_t dropped_ = 0;

  // Robot, client and scene names hold no '/'.
  static std::string key(const std::string& space, const std::string& client, const std::string& name) {
    return space + '/' + client + '/' + name;
  }
  const std::string& accountOf(const std::string& client) const;
  void eraseLocked(std::unordered_map<std::string, Entry>::iterator it);
};

}  // namespace roadmap
