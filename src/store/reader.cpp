#include "roadmap/store/reader.h"

#include <algorithm>
#include <stdexcept>

#include "format.h"
#include "hash.h"
#include "roadmap/store/fingerprint.h"
#include "roadmap/util/thread_pool.h"
#include "shard_file.h"

namespace roadmap {

std::shared_ptr<const Roadmap> Roadmap::openNewest(const std::string& store_dir, const OpenOptions& opts) {
  Catalog catalog(store_dir, false);
  auto rec = catalog.newestComplete();
  if (!rec) throw std::runtime_error(catalog.path() + ": no complete roadmap in this store");
  return open(store_dir, *rec, opts);
}

std::shared_ptr<const Roadmap> Roadmap::openNewest(const std::string& store_dir, const std::string& robot,
                                                   const OpenOptions& opts) {
  Catalog catalog(store_dir, false);
  auto rec = catalog.newestComplete(robot);
  if (!rec) throw std::runtime_error(catalog.path() + ": robot " + robot + " has no complete roadmap in this store");
  return open(store_dir, *rec, opts);
}

std::shared_ptr<const Roadmap> Roadmap::open(const std::string& store_dir, const RoadmapRecord& record,
                                             const OpenOptions& opts) {
  return std::shared_ptr<const Roadmap>(new Roadmap(store_dir, record, opts));
}

namespace {

// A record whose robot and discretization give no sample set is a damaged catalog row. `dir`: the roadmap's
// directory relative to the store.
SampleSet samplesOf(const std::string& dir, const RoadmapRecord& record) {
  try {
    return SampleSet(record.robot, record.disc);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(dir + ": roadmap " + record.id + ": " + e.what());
  }
}

}  // namespace

Roadmap::Roadmap(const std::string& store_dir, const RoadmapRecord& record, const OpenOptions& opts)
    : record_(record), samples_(samplesOf(record.directory, record)) {
  const std::string dir = record.directory;  // messages name files relative to the store, never the machine's paths
  if (record.status != "complete") throw std::runtime_error(dir + ": roadmap " + record.id + " is not complete");
  if (record.fingerprint != fingerprintHex(fingerprint(record.robot, record.disc)))
    throw std::runtime_error(dir + ": catalog fingerprint " + record.fingerprint +
                             " does not match its robot description and discretization (format version " +
                             std::to_string(record.format_version) + ", this program writes " +
                             std::to_string(kFormatVersion) + ")");
  if (record.samples_per_section != static_cast<uint64_t>(samples_.section(0).size()))
    throw std::runtime_error(dir + ": catalog says " + std::to_string(record.samples_per_section) +
                             " samples per section, the robot description gives " +
                             std::to_string(samples_.section(0).size()));
  if (record.shards.empty()) throw std::runtime_error(dir + ": catalog lists no shards");
  uint64_t expect_begin = 0;
  for (const ShardRecord& s : record.shards) {
    ShardExpectation e;
    e.fingerprint = std::stoull(record.fingerprint, nullptr, 16);
    e.shard_index = static_cast<uint32_t>(s.index);
    e.shard_count = static_cast<uint32_t>(record.shards.size());
    e.section_samples = sectionSampleCounts(samples_);
    e.grid = record.grid;
    e.cube_begin = s.cube_begin;
    e.cube_end = s.cube_end;
    e.id_count = s.id_count;
    e.bytes = s.bytes;
    if (s.cube_begin != expect_begin) throw std::runtime_error(dir + ": catalog shard ranges are not contiguous");
    expect_begin = s.cube_end;
    shards_.push_back(
        std::make_unique<MappedShard>(store_dir + "/" + dir + "/" + s.file_name, e, dir + "/" + s.file_name));
  }
  if (expect_begin != record.grid.cellCount()) throw std::runtime_error(dir + ": shards do not cover the cube grid");

  if (opts.verify_checksums) {
    std::vector<std::string> errors(shards_.size());
    ThreadPool pool(std::min<int>(resolveThreads(opts.threads), static_cast<int>(shards_.size())));
    pool.run(shards_.size(), [&](size_t k) {
      std::string got = fingerprintHex(hashBytes(shards_[k]->data(), shards_[k]->size()));
      if (got != record.shards[k].checksum)
        errors[k] = shards_[k]->path() + ": checksum " + got + " differs from the catalog's " +
                    record.shards[k].checksum + " (file corrupt)";
    });
    for (const std::string& e : errors)
      if (!e.empty()) throw std::runtime_error(e);
  }
}

Roadmap::~Roadmap() = default;

IdSpan Roadmap::configsIn(const CubeKey& cube) const {
  if (!record_.grid.contains(cube)) return {};
  uint64_t c = record_.grid.index(cube);
  auto it = std::upper_bound(shards_.begin(), shards_.end(), c,
                             [](uint64_t v, const std::unique_ptr<MappedShard>& s) { return v < s->cubeEnd(); });
  return (*it)->ids(c);
}

void Roadmap::checkIds(const IdSpan& ids, const CubeKey& cube) const {
  const uint64_t n = configurationCount();
  uint32_t worst = 0;
  for (uint32_t id : ids) worst = std::max(worst, id);  // branch-free; vectorizes
  if (!ids.empty() && worst >= n)
    throw StoreDamaged(id() + ": cube (" + std::to_string(cube.x) + ", " + std::to_string(cube.y) + ", " +
                       std::to_string(cube.z) + ") holds configuration id " + std::to_string(worst) +
                       ", beyond the roadmap's " + std::to_string(n) + " configurations (store damaged)");
}

}  // namespace roadmap
