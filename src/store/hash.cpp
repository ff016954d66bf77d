#include "hash.h"

#include <cstring>

namespace roadmap {
namespace {
constexpr uint64_t kMul = 0x9E3779B97F4A7C15ull;

uint64_t load64(const unsigned char* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];  // little-endian on any host
  return v;
}

uint64_t mix(uint64_t h) {
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ull;
  h ^= h >> 33;
  return h;
}
}  // namespace

void Hasher::block(const unsigned char* p) {
  for (int k = 0; k < 4; ++k) {
    uint64_t h = (lanes_[k] ^ load64(p + 8 * k)) * kMul;
    lanes_[k] = h ^ (h >> 29);
  }
}

void Hasher::update(const void* data, size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  total_ += size;
  if (pending_size_ > 0) {
    size_t take = 32 - pending_size_;
    if (take > size) take = size;
    std::memcpy(pending_ + pending_size_, p, take);
    pending_size_ += take;
    p += take;
    size -= take;
    if (pending_size_ < 32) return;
    block(pending_);
    pending_size_ = 0;
  }
  for (; size >= 32; size -= 32, p += 32) block(p);
  std::memcpy(pending_, p, size);
  pending_size_ = size;
}

uint64_t Hasher::finish() const {
  Hasher tail = *this;
  if (tail.pending_size_ > 0) {
    std::memset(tail.pending_ + tail.pending_size_, 0, 32 - tail.pending_size_);
    tail.block(tail.pending_);
  }
  uint64_t h = total_ * kMul;
  for (uint64_t lane : tail.lanes_) h = mix(h ^ lane) * kMul;
  return mix(h);
}

uint64_t hashBytes(const void* data, size_t size) {
  Hasher h;
  h.update(data, size);
  return h.finish();
}

}  // namespace roadmap
