// World-aligned workspace cubes (docs/spec.md 3).
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace roadmap {

struct CubeKey {
  int32_t x = 0, y = 0, z = 0;
  bool operator==(const CubeKey& o) const { return x == o.x && y == o.y && z == o.z; }
  bool operator!=(const CubeKey& o) const { return !(*this == o); }
};

// floor(p / d) per axis; the one definition the builder and every query use.
inline int32_t cubeCoord(double v, double d) { return static_cast<int32_t>(std::floor(v / d)); }
inline CubeKey cubeOf(const Eigen::Vector3d& p, double d) {
  return {cubeCoord(p[0], d), cubeCoord(p[1], d), cubeCoord(p[2], d)};
}
inline Eigen::Vector3d cubeCenter(const CubeKey& k, double d) {
  return {(k.x + 0.5) * d, (k.y + 0.5) * d, (k.z + 0.5) * d};
}

// A dense box of cubes, linearized x fastest: index = ((z - z0) * ny + (y - y0)) * nx + (x - x0).
struct CubeGrid {
  CubeKey origin;
  int32_t nx = 0, ny = 0, nz = 0;

  uint64_t cellCount() const { return static_cast<uint64_t>(nx) * ny * nz; }
  bool contains(const CubeKey& k) const {
    return k.x >= origin.x && k.y >= origin.y && k.z >= origin.z && k.x < origin.x + nx && k.y < origin.y + ny &&
           k.z < origin.z + nz;
  }
  uint64_t index(const CubeKey& k) const {
    return (static_cast<uint64_t>(k.z - origin.z) * ny + static_cast<uint64_t>(k.y - origin.y)) * nx +
           static_cast<uint64_t>(k.x - origin.x);
  }
  CubeKey key(uint64_t index) const {
    CubeKey k;
    k.x = origin.x + static_cast<int32_t>(index % nx);
    index /= nx;
    k.y = origin.y + static_cast<int32_t>(index % ny);
    k.z = origin.z + static_cast<int32_t>(index / ny);
    return k;
  }
};

}  // namespace roadmap
