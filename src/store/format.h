// On-disk constants of the roadmap store (private to the store layer). The byte layout they describe is
// specified in schema/roadmap_format.md; change both together and bump
// kFormatVersion (the fingerprint covers it, so old files are then refused).
#pragma once

#include <cstdint>

namespace roadmap {

constexpr char kShardMagic[8] = {'C', 'R', 'M', 'S', 'H', 'R', 'D', '1'};
constexpr uint32_t kFormatVersion = 1;
constexpr uint32_t kEndianTag = 0x01020304u;  // reads 04 03 02 01 on disk: little-endian
constexpr uint32_t kShardHeaderSize = 128;
constexpr uint32_t kSectionAlignment = 64;  // offsets table and id array start on 64-byte boundaries

constexpr int kCatalogSchemaVersion = 4;  // PRAGMA user_version of catalog.sqlite (readers also read 1 to 3)
constexpr const char* kRoadmapsDir = "roadmaps";

#pragma pack(push, 1)
struct ShardHeader {
  char magic[8];
  uint32_t format_version;
  uint32_t endian_tag;
  uint64_t fingerprint;
  uint32_t shard_index;
  uint32_t shard_count;
  int32_t grid_origin[3];
  uint32_t grid_dims[3];
  uint64_t cube_begin;  // first linear cube index held
  uint64_t cube_end;    // one past the last
  uint64_t id_count;
  uint64_t offsets_offset;  // byte offset of uint32 offsets[cube_end - cube_begin + 1]
  uint64_t ids_offset;      // byte offset of uint32 ids[id_count]
  uint64_t file_size;
  uint32_t samples_per_section;  // section 1's valid samples
  uint32_t section_count;        // 0: three sections of samples_per_section each; else 1 to 5
  uint32_t section_samples[4];   // sections 2 to section_count's valid samples when section_count != 0, else 0
};
#pragma pack(pop)
static_assert(sizeof(ShardHeader) == kShardHeaderSize, "shard header is 128 bytes");

}  // namespace roadmap
