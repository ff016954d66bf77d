#include "roadmap/scene_store.h"

#include <algorithm>

#include "roadmap/robot.h"

namespace roadmap {

// Scene names follow the rule of robot names: both appear in URLs.
bool validSceneName(const std::string& name) { return isValidRobotName(name); }

std::shared_ptr<const Scene> SceneStore::put(Scene scene, bool* replaced) {
  std::lock_guard<std::mutex> lock(mu_);
  const std::string k = key(scene.space, scene.name);
  auto existing = scenes_.find(k);
  if (replaced) *replaced = existing != scenes_.end();
  if (existing != scenes_.end()) eraseLocked(existing);
  scene.version = next_version_++;
  auto stored = std::make_shared<const Scene>(std::move(scene));
  // Older scenes go first, until the new one fits in bytes and in count.
  while (!lru_.empty() && (bytes_ + stored->bytes > limits_.budget_bytes || scenes_.size() + 1 > limits_.max_scenes)) {
    eraseLocked(scenes_.find(lru_.back()));
    ++dropped_;
  }
  lru_.push_front(k);
  scenes_[k] = Entry{stored, lru_.begin()};
  bytes_ += stored->bytes;
  return stored;
}

std::shared_ptr<const Scene> SceneStore::get(const std::string& space, const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = scenes_.find(key(space, name));
  if (it == scenes_.end()) return nullptr;
  lru_.splice(lru_.begin(), lru_, it->second.lru);
  return it->second.scene;
}

std::vector<std::shared_ptr<const Scene>> SceneStore::list(const std::string& space) const {
  std::vector<std::shared_ptr<const Scene>> out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [k, entry] : scenes_)
      if (entry.scene->space == space) out.push_back(entry.scene);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a->name < b->name; });
  return out;
}

std::shared_ptr<const Scene> SceneStore::remove(const std::string& space, const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = scenes_.find(key(space, name));
  if (it == scenes_.end()) return nullptr;
  std::shared_ptr<const Scene> removed = it->second.scene;
  eraseLocked(it);
  return removed;
}

size_t SceneStore::bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return bytes_;
}

uint64_t SceneStore::dropped() const {
  std::lock_guard<std::mutex> lock(mu_);
  return dropped_;
}

void SceneStore::eraseLocked(std::unordered_map<std::string, Entry>::iterator it) {
  bytes_ -= it->second.scene->bytes;
  lru_.erase(it->second.lru);
  scenes_.erase(it);
}

}  // namespace roadmap
