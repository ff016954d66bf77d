#include "roadmap/api/scene_store.h"

#include <algorithm>

#include "roadmap/model/robot.h"

namespace roadmap {

namespace {
const std::string kShared;  // the one account until the budget is divided
}

// Scene names follow the rule of robot names: both appear in URLs.
bool validSceneName(const std::string& name) { return isValidRobotName(name); }

const std::string& SceneStore::accountOf(const std::string& client) const { return divided_ ? client : kShared; }

std::shared_ptr<const Scene> SceneStore::put(Scene scene, bool* replaced) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!divided_ && accounts_.empty()) accounts_[kShared].share = {limits_.budget_bytes, limits_.max_scenes};
  auto account_it = accounts_.find(accountOf(scene.client));
  if (account_it == accounts_.end()) return nullptr;
  Account& account = account_it->second;
  const std::string k = key(scene.space, scene.client, scene.name);
  auto existing = scenes_.find(k);
  if (replaced) *replaced = existing != scenes_.end();
  if (existing != scenes_.end()) eraseLocked(existing);
  scene.version = next_version_++;
  auto stored = std::make_shared<const Scene>(std::move(scene));
  // The account's older scenes go first, until the new one fits in bytes and in count.
  while (!account.lru.empty() &&
         (account.bytes + stored->bytes > account.share.bytes || account.lru.size() + 1 > account.share.scenes)) {
    eraseLocked(scenes_.find(account.lru.back()));
    ++account.dropped;
    ++dropped_;
  }
  account.lru.push_front(k);
  scenes_[k] = Entry{stored, account.lru.begin()};
  account.bytes += stored->bytes;
  bytes_ += stored->bytes;
  return stored;
}

std::shared_ptr<const Scene> SceneStore::get(const std::string& space, const std::string& client,
                                             const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = scenes_.find(key(space, client, name));
  if (it == scenes_.end()) return nullptr;
  std::list<std::string>& lru = accounts_.at(accountOf(client)).lru;
  lru.splice(lru.begin(), lru, it->second.lru);
  return it->second.scene;
}

std::vector<std::shared_ptr<const Scene>> SceneStore::list(const std::string& space, const std::string& client) const {
  std::vector<std::shared_ptr<const Scene>> out;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [k, entry] : scenes_)
      if (entry.scene->space == space && entry.scene->client == client) out.push_back(entry.scene);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a->name < b->name; });
  return out;
}

std::shared_ptr<const Scene> SceneStore::remove(const std::string& space, const std::string& client,
                                                const std::string& name) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = scenes_.find(key(space, client, name));
  if (it == scenes_.end()) return nullptr;
  std::shared_ptr<const Scene> removed = it->second.scene;
  eraseLocked(it);
  return removed;
}

void SceneStore::divideAmong(const std::vector<std::string>& clients) {
  std::lock_guard<std::mutex> lock(mu_);
  const size_t n = std::max<size_t>(clients.size(), 1);
  const SceneShare each{limits_.budget_bytes / n, limits_.max_scenes / n};
  std::unordered_map<std::string, Account> kept;
  for (const std::string& c : clients) {
    auto it = divided_ ? accounts_.find(c) : accounts_.end();
    if (it != accounts_.end()) kept[c] = std::move(it->second);
    kept[c].share = each;
  }
  // Scenes of clients without a share go; a smaller share is kept at the client's next upload.
  for (auto it = scenes_.begin(); it != scenes_.end();) {
    if (kept.count(it->second.scene->client) && divided_) {
      ++it;
      continue;
    }
    bytes_ -= it->second.scene->bytes;
    it = scenes_.erase(it);
  }
  accounts_ = std::move(kept);
  divided_ = true;
}

SceneShare SceneStore::share(const std::string& client) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!divided_) return {limits_.budget_bytes, limits_.max_scenes};
  auto it = accounts_.find(client);
  return it == accounts_.end() ? SceneShare{} : it->second.share;
}

size_t SceneStore::bytes() const {
  std::lock_guard<std::mutex> lock(mu_);
  return bytes_;
}

uint64_t SceneStore::dropped() const {
  std::lock_guard<std::mutex> lock(mu_);
  return dropped_;
}

size_t SceneStore::bytes(const std::string& client) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = accounts_.find(accountOf(client));
  return it == accounts_.end() ? 0 : it->second.bytes;
}

uint64_t SceneStore::dropped(const std::string& client) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = accounts_.find(accountOf(client));
  return it == accounts_.end() ? 0 : it->second.dropped;
}

void SceneStore::eraseLocked(std::unordered_map<std::string, Entry>::iterator it) {
  Account& account = accounts_.at(accountOf(it->second.scene->client));
  account.bytes -= it->second.scene->bytes;
  bytes_ -= it->second.scene->bytes;
  account.lru.erase(it->second.lru);
  scenes_.erase(it);
}

}  // namespace roadmap
