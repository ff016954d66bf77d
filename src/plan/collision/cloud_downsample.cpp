#include "roadmap/cloud_downsample.h"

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

 private:
  std::vector<uint32_t> slots_;
  size_t mask_ = 0;
};

}  // namespace

std::vector<Eigen::Vector3d> downsampleToVoxels(const std::vector<Eigen::Vector3d>& points, double voxel) {
  struct Kept {
    int64_t x, y, z;   // the voxel
    size_t index;
    double distance2;  // to the voxel's centre
  };
  std::vector<Kept> kept;
  kept.reserve(points.size());
  Slots slots(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d cell = (points[i] / voxel).array().floor();
    const int64_t x = static_cast<int64_t>(cell.x()), y = static_cast<int64_t>(cell.y()), z = static_cast<int64_t>(cell.z());
    const double d2 = (points[i] - voxel * (cell + Eigen::Vector3d::Constant(0.5))).squaredNorm();
    uint32_t& slot = slots.find(hashOf(x, y, z), [&](uint32_t k) { return kept[k].x == x && kept[k].y == y && kept[k].z == z; });
    if (slot == 0) {
      kept.push_back({x, y, z, i, d2});
      slot = static_cast<uint32_t>(kept.size());
    } else if (d2 < kept[slot - 1].distance2) {
      kept[slot - 1].index = i;
      kept[slot - 1].distance2 = d2;
    }
  }
  std::vector<char> keep(points.size(), 0);
  for (const Kept& k : kept) keep[k.index] = 1;
  std::vector<Eigen::Vector3d> out;
  out.reserve(kept.size());
  for (size_t i = 0; i < points.size(); ++i)
    if (keep[i]) out.push_back(points[i]);
  return out;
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
