// The robots a server answers for (docs/spec.md 12.3): one Engine per robot over that robot's newest
// complete roadmap, mapped on first use. Each robot is ready or unready on its own: one whose roadmap is
// missing or fails to map is unready with the reason while the others serve. Thread-safe.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "roadmap/api/engine.h"

namespace roadmap::server {

struct RobotStatus {
  std::string name;
  bool is_default = false;
  bool ready = false;  // mapped, or has a complete roadmap not yet found unmappable
  bool mapped = false;
  bool loading = false;                  // being mapped now, none mapped before
  std::string reason;                    // why it is unready
  std::optional<RoadmapRecord> roadmap;  // the one served when mapped, else the newest complete one
  std::string warning;                   // ready, but its files are no longer in the store as its catalog records them
};

class RobotRegistry {
 public:
  static constexpr std::chrono::milliseconds kFileCheckInterval{1000};
  struct FileCheck {
    bool wrong_size = false;  // else, when text is set, missing
    std::string text;         // what is wrong, naming the file relative to the store; "" when nothing is
  };

  // Every engine it maps answers scenes from `scenes` (may be null: no scenes).
  RobotRegistry(std::string store_dir, OpenOptions open, ThreadPool* pool, EngineLimits limits,
                std::shared_ptr<SceneStore> scenes = nullptr);

  // Reads the catalog again: new robots appear, robots gone from it disappear, and every robot in use
  // (mapped, or found unready) whose newest roadmap changed is mapped anew and switched to. Requests in
  // flight keep the engine they hold. Unready robots are retried. Returns one line per change, for the
  // log. Throws std::runtime_error when the catalog cannot be read or holds no complete roadmap at all.
  std::vector<std::string> refresh();

  // The engine of robot `name` ("" for the store's default robot), mapped on first use; requests for a
  // robot being mapped wait for that mapping. Throws RequestError: not_ready before the catalog was
  // first read, robot_not_found, robot_unready (the message says why).
  std::shared_ptr<const Engine> engine(const std::string& name);

  // Never waits for a mapping. Sorted by name. Each looks at the files of every robot's roadmap (stat only,
  // at most once per kFileCheckInterval per robot): one unmapped whose file is missing or of another size
  // than its catalog's is unready, so is one mapped whose file has another size; one mapped whose files
  // were removed stays ready (its mapping holds the pages) with a warning.
  std::vector<RobotStatus> statuses() const;
  std::optional<RobotStatus> status(const std::string& name) const;  // "" for the default robot
  bool holds(const std::string& name) const;                         // a robot of the store
  std::string defaultRobot() const;                                  // "" before the catalog was first read

 private:
  struct Entry;
  std::string store_dir_;
  OpenOptions open_;
  ThreadPool* pool_;
  EngineLimits limits_;
  std::shared_ptr<SceneStore> scenes_;

  std::mutex refresh_mu_;  // one refresh at a time
  mutable std::mutex mu_;  // guards the map and every entry's fields but its load_mu
  std::map<std::string, std::shared_ptr<Entry>> entries_;
  std::string default_;
  bool catalog_read_ = false;

  std::shared_ptr<Entry> find(const std::string& name) const;  // under mu_
  RobotStatus statusOf(const Entry& e) const;                  // under mu_
  void recheckFiles() const;                                   // mu_ not held; stats outside it
  // Maps `record` for `e`; on success it becomes the engine of `e` (if still its newest), on failure
  // the reason is kept. Called with e.load_mu held, mu_ not held.
  std::shared_ptr<const Engine> map(Entry& e, const RoadmapRecord& record, std::string* failure);
};

}  // namespace roadmap::server
