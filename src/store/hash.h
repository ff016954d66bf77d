// The 64-bit hash used for fingerprints and shard checksums; its exact
// definition is in schema/roadmap_format.md ("Hash").
#pragma once

#include <cstddef>
#include <cstdint>

namespace roadmap {

class Hasher {
 public:
  void update(const void* data, size_t size);
  uint64_t finish() const;

 private:
  uint64_t lanes_[4] = {0x243F6A8885A308D3ull, 0x13198A2E03707344ull, 0xA4093822299F31D0ull, 0x082EFA98EC4E6C89ull};
  unsigned char pending_[32] = {};
  size_t pending_size_ = 0;
  uint64_t total_ = 0;
  void block(const unsigned char* p);
};

uint64_t hashBytes(const void* data, size_t size);

}  // namespace roadmap
