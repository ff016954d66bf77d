#include "roadmap/collision/cloud_downsample.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace roadmap {

namespace {

uint64_t mix(uint64_t h) {  // splitmix64's finalizer
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  return h ^ (h >> 31);
}
uint64_t hashOf(uint64_t x, uint64_t y, uint64_t z) { return mix(x + mix(y + mix(z))); }

// An open-addressing set of entry numbers (0 free, k + 1 for entry k) with at least twice as many slots
// as entries: find(hash, same) returns the slot holding an entry `same` accepts, or the free slot where
// it belongs.
class Slots {
 public:
  explicit Slots(size_t entries) {
    size_t n = 16;
    while (n < 2 * entries) n *= 2;
    slots_.assign(n, 0);
    mask_ = n - 1;
  }
  template <class Same>
  uint32_t& find(uint64_t hash, Same&& same) {
    for (size_t at = hash & mask_;; at = (at + 1) & mask_) {
      uint32_t& s = slots_[at];
      if (s == 0 || same(s - 1)) return s;
    }
  }
  template <class Visit>
  void forEach(Visit&& visit) const {
    for (uint32_t s : slots_)
      if (s != 0) visit(s - 1);
  }

 private:
  std::vector<uint32_t> slots_;
  size_t mask_ = 0;
};

}  // namespace

std::vector<Eigen::Vector3d> downsampleToVoxels(std::vector<Eigen::Vector3d> points, double voxel) {
  // A slot holds the point kept so far for its voxel; the voxel and the distance are computed again
  // from it (the same arithmetic), which costs less than the memory to hold them.
  auto cellOf = [&](size_t i) -> Eigen::Vector3d { return (points[i] / voxel).array().floor(); };
  auto distance2 = [&](size_t i, const Eigen::Vector3d& cell) {
    return (points[i] - voxel * (cell + Eigen::Vector3d::Constant(0.5))).squaredNorm();
  };
  Slots slots(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d cell = cellOf(i);
    const int64_t x = static_cast<int64_t>(cell.x()), y = static_cast<int64_t>(cell.y());
    const int64_t z = static_cast<int64_t>(cell.z());
    uint32_t& slot = slots.find(hashOf(x, y, z), [&](uint32_t k) {
      const Eigen::Vector3d c = cellOf(k);
      return static_cast<int64_t>(c.x()) == x && static_cast<int64_t>(c.y()) == y && static_cast<int64_t>(c.z()) == z;
    });
    if (slot == 0 || distance2(i, cell) < distance2(slot - 1, cell)) slot = static_cast<uint32_t>(i + 1);
  }
  std::vector<char> keep(points.size(), 0);
  slots.forEach([&](uint32_t k) { keep[k] = 1; });
  size_t kept = 0;  // in input order, in place
  for (size_t i = 0; i < points.size(); ++i)
    if (keep[i]) points[kept++] = points[i];
  points.resize(kept);
  points.shrink_to_fit();
  return points;
}

namespace {

uint64_t bitsOf(double v) {
  v += 0.0;  // -0 becomes +0
  uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace

std::vector<Eigen::Vector3d> withoutDuplicates(std::vector<Eigen::Vector3d> points) {
  Slots slots(points.size());
  size_t kept = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const uint64_t x = bitsOf(points[i].x()), y = bitsOf(points[i].y()), z = bitsOf(points[i].z());
    // Entries are kept points: points[0, kept) are never written again.
    uint32_t& slot = slots.find(hashOf(x, y, z), [&](uint32_t k) {
      return bitsOf(points[k].x()) == x && bitsOf(points[k].y()) == y && bitsOf(points[k].z()) == z;
    });
    if (slot != 0) continue;
    points[kept] = points[i];
    slot = static_cast<uint32_t>(++kept);
  }
  points.resize(kept);
  return points;
}

}  // namespace roadmap
