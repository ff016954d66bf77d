#include "roadmap/server/robot_registry.h"

#include <sys/stat.h>

#include <stdexcept>

#include "roadmap/server/routes.h"
#include "roadmap/server/store_robots.h"

namespace roadmap::server {

struct RobotRegistry::Entry {
  std::string name;
  std::mutex load_mu;                    // held while this robot is mapped
  std::optional<RoadmapRecord> newest;   // the catalog's newest complete roadmap
  std::shared_ptr<const Engine> engine;  // mapped, or null
  std::string failure;                   // why `newest` could not be mapped; cleared by refresh()
  bool loading = false;
  // The last look at the served (or newest) roadmap's files: when, of which roadmap, and what was wrong.
  std::chrono::steady_clock::time_point checked{};
  std::string checked_id;
  FileCheck files;
};

namespace {

// stat of every shard file of `r`, none read: a missing file, or one of another size than the catalog's.
RobotRegistry::FileCheck checkFiles(const std::string& store_dir, const RoadmapRecord& r) {
  for (const ShardRecord& s : r.shards) {
    const std::string name = r.directory + "/" + s.file_name;
    struct stat st {};
    if (::stat((store_dir + "/" + name).c_str(), &st) != 0)
      return {false, "roadmap " + r.id + ": its file " + name + " is missing from the store"};
    if (static_cast<uint64_t>(st.st_size) != s.bytes)
      return {true, "roadmap " + r.id + ": its file " + name + " is " + std::to_string(st.st_size) +
                        " bytes, the catalog records " + std::to_string(s.bytes)};
  }
  return {};
}

// A reason the API shows names files relative to the store: the store's own path is the server's business.
std::string withoutStorePath(std::string text, const std::string& store_dir) {
  const std::string prefix = store_dir + "/";
  for (size_t at; (at = text.find(prefix)) != std::string::npos;) text.erase(at, prefix.size());
  return text;
}

}  // namespace

void RobotRegistry::recheckFiles() const {
  const auto now = std::chrono::steady_clock::now();
  std::vector<std::pair<std::shared_ptr<Entry>, RoadmapRecord>> due;
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [name, e] : entries_) {
      if (!e->engine && !e->newest) continue;
      const std::string& id = e->engine ? e->engine->roadmap().id() : e->newest->id;
      if (id == e->checked_id && now - e->checked < kFileCheckInterval) continue;
      e->checked = now;
      due.emplace_back(e, e->engine ? e->engine->roadmap().record() : *e->newest);
    }
  }
  for (auto& [e, r] : due) {
    FileCheck result = checkFiles(store_dir_, r);
    std::lock_guard<std::mutex> lock(mu_);
    e->checked_id = r.id;
    e->files = std::move(result);
  }
}

RobotRegistry::RobotRegistry(std::string store_dir, OpenOptions open, ThreadPool* pool, EngineLimits limits,
                             std::shared_ptr<SceneStore> scenes)
    : store_dir_(std::move(store_dir)), open_(open), pool_(pool), limits_(limits), scenes_(std::move(scenes)) {}

std::shared_ptr<RobotRegistry::Entry> RobotRegistry::find(const std::string& name) const {
  auto it = entries_.find(name.empty() ? default_ : name);
  return it == entries_.end() ? nullptr : it->second;
}

std::shared_ptr<const Engine> RobotRegistry::map(Entry& e, const RoadmapRecord& record, std::string* failure) {
  std::shared_ptr<const Engine> engine;
  try {
    engine = std::make_shared<Engine>(Roadmap::open(store_dir_, record, open_), pool_, limits_, scenes_);
  } catch (const std::exception& ex) {
    *failure = "roadmap " + record.id + " cannot be mapped: " + withoutStorePath(ex.what(), store_dir_);
  }
  std::lock_guard<std::mutex> lock(mu_);
  e.loading = false;
  const bool still_newest = e.newest && e.newest->id == record.id;
  if (!engine) {
    if (still_newest) e.failure = *failure;
    return nullptr;
  }
  if (still_newest) e.engine = engine;
  return engine;
}

std::vector<std::string> RobotRegistry::refresh() {
  std::lock_guard<std::mutex> serial(refresh_mu_);
  StoreRobots store = readStoreRobots(store_dir_);
  bool any = false;
  for (const StoreRobot& r : store.robots) any = any || r.newest.has_value();
  if (!any) throw std::runtime_error(store_dir_ + "/" + kCatalogFile + ": no complete roadmap in this store");

  std::vector<std::string> log;
  std::vector<std::shared_ptr<Entry>> to_map;
  {
    std::lock_guard<std::mutex> lock(mu_);
    std::map<std::string, std::shared_ptr<Entry>> next;
    for (const StoreRobot& r : store.robots) {
      auto it = entries_.find(r.name);
      std::shared_ptr<Entry> e = it != entries_.end() ? it->second : std::make_shared<Entry>();
      if (it == entries_.end()) {
        e->name = r.name;
        if (catalog_read_) log.push_back("robot " + r.name + ": new in the store");
      }
      const bool in_use = e->engine || !e->failure.empty();
      e->newest = r.newest;
      e->failure.clear();
      if (!r.newest)
        e->failure = "no complete roadmap for this robot in the store";
      else if (in_use && (!e->engine || e->engine->roadmap().id() != r.newest->id))
        to_map.push_back(e);
      next[r.name] = e;
    }
    for (const auto& [name, e] : entries_)
      if (!next.count(name)) log.push_back("robot " + name + ": no longer in the store");
    entries_ = std::move(next);
    default_ = store.default_robot;
    catalog_read_ = true;
  }
  for (const std::shared_ptr<Entry>& e : to_map) {
    std::lock_guard<std::mutex> loading(e->load_mu);
    std::optional<RoadmapRecord> record;
    std::string before;
    {
      std::lock_guard<std::mutex> lock(mu_);
      record = e->newest;
      if (e->engine) before = e->engine->roadmap().id();
      if (!record || before == record->id) continue;
      if (!e->engine) e->loading = true;
    }
    std::string failure;
    if (map(*e, *record, &failure))
      log.push_back("robot " + e->name + ": " +
                    (before.empty() ? "serving roadmap " : "switched from roadmap " + before + " to ") + record->id);
    else
      log.push_back("robot " + e->name + ": " + failure + (before.empty() ? "" : "; still serving roadmap " + before));
  }
  return log;
}

std::shared_ptr<const Engine> RobotRegistry::engine(const std::string& name) {
  std::shared_ptr<Entry> e;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!catalog_read_) throw RequestError(ErrorCode::NotReady, "the roadmap is still loading");
    if (!name.empty() && !isValidRobotName(name))
      throw RequestError(ErrorCode::RobotNotFound, std::string("no such robot: ") + kRobotNameRule);
    e = find(name);
    if (!e) throw RequestError(ErrorCode::RobotNotFound, "the store holds no robot named " + name);
    if (e->engine) return e->engine;
    if (!e->failure.empty())
      throw RequestError(ErrorCode::RobotUnready, "robot " + e->name + " is unready: " + e->failure);
  }
  std::lock_guard<std::mutex> loading(e->load_mu);  // requests for a robot being mapped wait here
  std::optional<RoadmapRecord> record;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (e->engine) return e->engine;
    if (!e->failure.empty())
      throw RequestError(ErrorCode::RobotUnready, "robot " + e->name + " is unready: " + e->failure);
    record = e->newest;
    e->loading = true;
  }
  std::string failure;
  std::shared_ptr<const Engine> engine = map(*e, *record, &failure);
  if (!engine) throw RequestError(ErrorCode::RobotUnready, "robot " + e->name + " is unready: " + failure);
  return engine;
}

RobotStatus RobotRegistry::statusOf(const Entry& e) const {
  RobotStatus s;
  s.name = e.name;
  s.is_default = e.name == default_;
  s.mapped = e.engine != nullptr;
  s.loading = e.loading && !s.mapped;
  // The check is of the roadmap it serves (or would map): a mapped one whose files were unlinked still answers
  // from its mapping; one whose file now has another size does not match its catalog and is unready.
  const bool checked = e.checked_id == (e.engine ? e.engine->roadmap().id() : e.newest ? e.newest->id : "");
  const FileCheck files = checked ? e.files : FileCheck{};
  s.ready = (s.mapped && !files.wrong_size) ||
            (!s.mapped && e.newest && e.failure.empty() && !s.loading && files.text.empty());
  if (!s.ready) s.reason = s.loading ? "its roadmap is being mapped" : !e.failure.empty() ? e.failure : files.text;
  if (s.ready && !files.text.empty())
    s.warning = files.text + "; it answers from its mapping, a restart or reload cannot map it again";
  if (e.engine)
    s.roadmap = e.engine->roadmap().record();
  else
    s.roadmap = e.newest;
  return s;
}

std::vector<RobotStatus> RobotRegistry::statuses() const {
  recheckFiles();
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<RobotStatus> out;
  for (const auto& [name, e] : entries_) out.push_back(statusOf(*e));
  return out;
}

std::optional<RobotStatus> RobotRegistry::status(const std::string& name) const {
  recheckFiles();
  std::lock_guard<std::mutex> lock(mu_);
  std::shared_ptr<Entry> e = find(name);
  if (!e) return std::nullopt;
  return statusOf(*e);
}

bool RobotRegistry::holds(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mu_);
  return entries_.count(name) > 0;
}

std::string RobotRegistry::defaultRobot() const {
  std::lock_guard<std::mutex> lock(mu_);
  return default_;
}

}  // namespace roadmap::server
