#include "roadmap/cloud_downsample.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <unordered_map>
#include <unordered_set>

namespace roadmap {

namespace {

struct VoxelKey {
  int64_t x, y, z;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct VoxelHash {
  size_t operator()(const VoxelKey& k) const {
    uint64_t h = static_cast<uint64_t>(k.x) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<uint64_t>(k.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<uint64_t>(k.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    return static_cast<size_t>(h);
  }
};

}  // namespace

std::vector<Eigen::Vector3d> downsampleToVoxels(const std::vector<Eigen::Vector3d>& points, double voxel) {
  struct Kept {
    size_t index;
    double distance2;  // to the voxel's centre
  };
  std::unordered_map<VoxelKey, Kept, VoxelHash> kept;
  kept.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d cell = (points[i] / voxel).array().floor();
    const VoxelKey key{static_cast<int64_t>(cell.x()), static_cast<int64_t>(cell.y()), static_cast<int64_t>(cell.z())};
    const double d2 = (points[i] - voxel * (cell + Eigen::Vector3d::Constant(0.5))).squaredNorm();
    auto [it, inserted] = kept.try_emplace(key, Kept{i, d2});
    if (!inserted && d2 < it->second.distance2) it->second = {i, d2};
  }
  std::vector<size_t> indices;
  indices.reserve(kept.size());
  for (const auto& [key, k] : kept) indices.push_back(k.index);
  std::sort(indices.begin(), indices.end());
  std::vector<Eigen::Vector3d> out;
  out.reserve(indices.size());
  for (size_t i : indices) out.push_back(points[i]);
  return out;
}

namespace {

struct PointKey {
  uint64_t x, y, z;
  bool operator==(const PointKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PointHash {
  size_t operator()(const PointKey& k) const {
    return static_cast<size_t>((k.x * 0x9E3779B97F4A7C15ull) ^ (k.y * 0xC2B2AE3D27D4EB4Full) ^
                               (k.z * 0x165667B19E3779F9ull));
  }
};
uint64_t bitsOf(double v) {
  v += 0.0;  // -0 becomes +0
  uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace

std::vector<Eigen::Vector3d> withoutDuplicates(std::vector<Eigen::Vector3d> points) {
  std::unordered_set<PointKey, PointHash> seen;
  seen.reserve(points.size());
  size_t kept = 0;
  for (size_t i = 0; i < points.size(); ++i)
    if (seen.insert({bitsOf(points[i].x()), bitsOf(points[i].y()), bitsOf(points[i].z())}).second)
      points[kept++] = points[i];
  points.resize(kept);
  return points;
}

}  // namespace roadmap
