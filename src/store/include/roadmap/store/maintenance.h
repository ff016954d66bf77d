// Upkeep of a store, done by its builder (roadmap-build): recovery from a lost or corrupt catalog, and
// retention of old roadmaps. Each call is safe beside servers reading the store; builders serialize on
// the store's build lock (StoreBuildLock) and on the catalog (SQLite locks, waited for).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "roadmap/store/catalog.h"

namespace roadmap {

// Each roadmap directory holds its own catalog row and shard rows as JSON, written before publication,
// so that a catalog can be rebuilt from the directories (schema/roadmap_format.md).
constexpr const char* kManifestFile = "roadmap.json";
nlohmann::json manifestJson(const RoadmapRecord& record);
RoadmapRecord manifestRecord(const nlohmann::json& manifest);  // throws std::runtime_error naming what is missing
void writeManifest(const std::string& dir, const RoadmapRecord& record);  // written and fsynced

// If DIR/catalog.sqlite exists and SQLite cannot read it (not a database, or its integrity check fails),
// renames it (and its journal) to catalog.sqlite.corrupt-<UTC time>. Returns what it did, one line each.
// A catalog locked by another process is waited for (10 s), then this throws and leaves it alone; so does
// any failure that is not damage (permissions, I/O).
std::vector<std::string> setAsideUnreadableCatalog(const std::string& store_dir);

// Registers every roadmap directory the catalog has no row for, if its manifest, shard headers and checksums
// verify; a directory that does not verify is renamed to .unrecovered-<name> (kept, never served).
std::vector<std::string> adoptOrphanRoadmaps(Catalog& catalog, const std::string& store_dir);

// Keeps the `keep` (>= 1) newest complete roadmaps of `robot`, so the one servers load for it is always kept;
// other robots' roadmaps are left alone. The others are marked 'removed' in one transaction first (no
// server starting or reloading picks them after it), then their directories deleted; a server still
// mapping one keeps its mapping (unlink never unmaps).
std::vector<std::string> applyRetention(Catalog& catalog, const std::string& store_dir, const std::string& robot,
                                        int keep);

// One builder at a time in a store: an exclusive flock on DIR/.build-lock, held while it lives (the kernel
// drops it when the process dies). A second builder waits (saying so through `notice`) until the first is
// done. Creates DIR if needed.
constexpr const char* kBuildLockFile = ".build-lock";
class StoreBuildLock {
 public:
  StoreBuildLock(const std::string& store_dir, const std::function<void(const std::string&)>& notice);
  ~StoreBuildLock();
  StoreBuildLock(const StoreBuildLock&) = delete;
  StoreBuildLock& operator=(const StoreBuildLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

// A directory and the files in it (roadmap directories hold no subdirectories).
void removeTree(const std::string& dir);

}  // namespace roadmap
