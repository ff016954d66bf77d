// Writing and mapping one shard file (layout: schema/roadmap_format.md).
#pragma once

#include <cstdint>
#include <string>

#include "format.h"
#include "roadmap/model/cube.h"
#include "roadmap/model/discretization.h"
#include "roadmap/store/reader.h"

namespace roadmap {

// Every section's valid sample count, from the base.
using SectionSampleCounts = PerSection<uint32_t>;
SectionSampleCounts sectionSampleCounts(const SampleSet& samples);

struct ShardContents {
  uint64_t fingerprint = 0;
  uint32_t shard_index = 0, shard_count = 0;
  SectionSampleCounts section_samples;
  CubeGrid grid;
  uint64_t cube_begin = 0, cube_end = 0;
  const uint32_t* offsets = nullptr;  // cube_end - cube_begin + 1 entries, offsets[0] == 0
  const uint32_t* ids = nullptr;      // offsets[cube_end - cube_begin] entries
};

struct WrittenShard {
  uint64_t bytes = 0;
  uint64_t checksum = 0;
};

// Writes a new file (fails if it exists), fsyncs it, returns size and checksum.
WrittenShard writeShardFile(const std::string& path, const ShardContents& contents);

// What the catalog says a shard must be; the mapped file is checked against it.
struct ShardExpectation {
  uint64_t fingerprint = 0;
  uint32_t shard_index = 0, shard_count = 0;
  SectionSampleCounts section_samples;
  CubeGrid grid;
  uint64_t cube_begin = 0, cube_end = 0, id_count = 0, bytes = 0;
};

// A read-only mapping of one shard. Immutable once constructed; thread-safe.
class MappedShard {
 public:
  // Throws std::runtime_error whose message names the file (as `name`: its path relative to the store)
  // and what differs; so do the errors of ids() and checkSize(), and path().
  MappedShard(const std::string& path, const ShardExpectation& expect, const std::string& name);
  ~MappedShard();
  MappedShard(const MappedShard&) = delete;
  MappedShard& operator=(const MappedShard&) = delete;

  uint64_t cubeBegin() const { return begin_; }
  uint64_t cubeEnd() const { return end_; }
  // Ids of the cube with linear index `cube` (cubeBegin() <= cube < cubeEnd()). The offsets are read
  // from the mapping at every call and checked, so a file changed after it was mapped is never read
  // out of range: throws StoreDamaged instead. The file's size is checked first (fstat of the open
  // file), so a file truncated after it was mapped is an error, not a SIGBUS at the read; a truncation
  // between this check and the caller's read of the span can still raise SIGBUS (a narrow window).
  IdSpan ids(uint64_t cube) const;
  // Throws StoreDamaged if the file is now shorter than when it was mapped.
  void checkSize() const;
  const void* data() const { return data_; }
  uint64_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  void* data_ = nullptr;
  int fd_ = -1;  // kept open for checkSize()
  uint64_t size_ = 0, begin_ = 0, end_ = 0, id_count_ = 0;
  const uint32_t* offsets_ = nullptr;
  const uint32_t* ids_ = nullptr;
};

}  // namespace roadmap
