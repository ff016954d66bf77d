// Batch rebuilds of a fleet (docs/spec.md 12.3): every robot whose description has no complete roadmap of
// the same fingerprint in the store is built, the others are skipped. Each build runs in a child process of
// its own, so that one robot's failure (a bad file, an invalid description, a full disk, a killed build)
// neither stops nor damages the others; a killed batch kills its builds (their rows become 'abandoned' and
// their directories are removed by the next build), and run again builds only what is missing.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "roadmap/model/robot.h"

namespace roadmap {

// The description files of a batch: PATH is a folder (its *.json files, sorted by name) or a file listing
// one path a line (relative to the list's folder; blank lines and lines starting with '#' skipped).
// Throws std::runtime_error naming PATH if it cannot be read (or is a list that is not a regular file).
std::vector<std::string> batchSources(const std::string& path);

// A description file read whole: refused without blocking unless it is a regular file (a directory, a FIFO,
// a device) of at most kMaxDescriptionBytes. Throws std::invalid_argument naming PATH and what is wrong.
constexpr uint64_t kMaxDescriptionBytes = 1 << 20;
std::string readRegularFile(const std::string& path, uint64_t max_bytes);
nlohmann::json readDescriptionFile(const std::string& path);

// Why a build of this robot would not fit `budget` (its estimated peak, the budget, and the largest
// samples per actuator or the budget that would fit), or "" when it fits.
std::string overMemoryBudget(const RobotDescription& robot, const Discretization& disc, int threads, uint64_t budget);

// The memory of the machine a batch may plan with: 80% of the available memory (MemAvailable, bounded by
// the cgroup's limit when there is one).
uint64_t defaultMemoryBudget();

// The flags a build was given: they fill in what a description leaves out, and a description that says
// otherwise is refused (a flag is never silently ignored).
struct GivenFlags {
  bool name = false, samples = false, range = false, cube = false;
};
// Why `parsed` (read with `flags` as its fallback) contradicts a given flag, or "" when it does not.
std::string flagConflict(const NamedRobot& parsed, const NamedRobot& flags, const GivenFlags& given);

struct BatchOptions {
  std::string store_dir;
  std::vector<std::string> sources;  // description files, in order
  NamedRobot fallback;               // what a description leaves out (flags, else the defaults)
  GivenFlags given;                  // which of fallback's fields are flags
  int jobs = 1;                      // robots built at once, at most
  uint64_t memory_budget = 0;        // the estimates of the builds running at once stay within it; 0: default
  int threads = 0;                   // threads of all builds together; 0: every core
  uint64_t shard_ids = 0;            // 0: the builder's default
  int keep = 2;                      // retention per robot after its build
  // Called from the batch's process with one line (progress of a robot, of the batch, notices).
  std::function<void(const std::string& line)> report;
};

struct BatchItem {
  std::string source;
  std::string name;         // empty if the description could not be read
  std::string fingerprint;  // empty if the description could not be read
  std::string status;       // "built", "skipped" or "failed"
  std::string roadmap_id;   // built, or the complete roadmap a skip found
  std::string error;        // why it failed
  uint64_t configurations = 0, estimated_peak_bytes = 0, peak_rss_bytes = 0;
  double seconds = 0;  // of its build (or of its check, when skipped)
};

struct BatchResult {
  std::vector<BatchItem> items;  // in the order of the sources
  int built = 0, skipped = 0, failed = 0;
  double wall_seconds = 0;
  int jobs = 1;
  uint64_t memory_budget = 0;
  nlohmann::json toJson(const std::string& store_dir) const;
};

// Holds the store's build lock for the whole batch (its builds share it). Never throws for one robot's
// failure; throws std::runtime_error only when the store itself cannot be used (lock, catalog).
BatchResult runBatch(const BatchOptions& options);

}  // namespace roadmap
