// A voxel distance field over a point cloud: certified lower bounds of the distance to the
// nearest cloud point, for the point cloud obstacle's cheap decisions (docs/obstacles.md,
// docs/spec.md 12.2). Immutable after construction; thread-safe to read.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "roadmap/core/deadline.h"
#include "roadmap/util/thread_pool.h"

namespace roadmap {

// How a point cloud obstacle builds its field. An empty region builds none.
struct DistanceFieldOptions {
  Eigen::AlignedBox3d region;           // where queries are expected: the arm's workspace plus a margin
  double voxel_size = 0;                // metres; 0: chosen from the cloud (chooseVoxelSize)
  size_t max_bytes = size_t{32} << 20;  // the field's memory; coarser voxels (or no field) beyond it
  double arm_radius = 0;                // expected arm radius, for the automatic voxel size
  Deadline deadline;                    // past it no field is built (the cloud stays exact, only slower)
  ThreadPool* pool = nullptr;           // shares the build's line passes; the field is the same whatever its size
};

// The voxels the field never goes below or above, metres (docs/obstacles.md).
constexpr double kFieldMinVoxel = 2e-3;
constexpr double kFieldMaxVoxel = 0.064;
// A point cloud's field covers the cloud's bounding box grown by this (metres) within the region; beyond,
// the box's distance is the bound.
constexpr double kFieldCloudMargin = 0.1;

// The automatic voxel size: the reach of the collision test (point radius plus arm radius), within
// [8 mm, 16 mm]. docs/obstacles.md says why.
double chooseVoxelSize(double point_radius, double arm_radius);

class DistanceField {
 public:
  // The field over `points` in `box` (clipped to the cloud's bounding box grown by `margin`),
  // with voxels of `voxel` metres grown by 1.25x until the grid fits max_bytes (decided before any
  // allocation); nullptr when the box is empty, the voxels would exceed kFieldMaxVoxel, or the
  // options' deadline passes while it is built.
  static std::unique_ptr<const DistanceField> build(const std::vector<Eigen::Vector3d>& points,
                                                    const DistanceFieldOptions& options, double margin);

  // A certified lower bound of the distance from p to the nearest cloud point: the grid distance
  // of p's voxel centre minus the voxel's full diagonal, and for the points beyond the grid the
  // distance to the faces they lie beyond (docs/obstacles.md proves it); -infinity outside the grid.
  double lowerBound(const Eigen::Vector3d& p) const {
    const size_t v = voxelOf(p);
    if (v == kOutside) return -std::numeric_limits<double>::infinity();
    double bound = grid_[v] - diagonal_;
    for (int a = 0; a < 3; ++a) {
      if (beyond_min_[a]) bound = std::min(bound, p[a] - box_min_[a]);
      if (beyond_max_[a]) bound = std::min(bound, box_max_[a] - p[a]);
    }
    return bound - kSlack;
  }
  // An upper bound of the distance from p to the nearest cloud point (a point inside the grid lies
  // within it); +infinity outside the grid or when no point lies inside.
  double upperBound(const Eigen::Vector3d& p) const {
    const size_t v = voxelOf(p);
    return v == kOutside ? std::numeric_limits<double>::infinity()
                         : grid_[v] * (1 + kUpperSlack) + diagonal_ + kUpperSlack;
  }

  double voxelSize() const { return voxel_; }
  Eigen::Vector3i dims() const { return {nx_, ny_, nz_}; }
  const Eigen::Vector3d& origin() const { return origin_; }  // corner of voxel (0, 0, 0)
  size_t bytes() const { return sizeof(*this) + grid_.capacity() * sizeof(float); }

 private:
  static constexpr size_t kOutside = ~size_t{0};
  static constexpr double kSlack = 1e-9;       // rounding of the voxel index (coordinates of ~1 m)
  static constexpr double kUpperSlack = 1e-6;  // relative and absolute: the float grid distance is rounded down
  DistanceField() = default;
  size_t voxelOf(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d u = (p - origin_) * inv_voxel_;
    if (!(u.x() >= 0 && u.y() >= 0 && u.z() >= 0 && u.x() < nx_ && u.y() < ny_ && u.z() < nz_)) return kOutside;
    const size_t i = static_cast<size_t>(u.x()), j = static_cast<size_t>(u.y()), k = static_cast<size_t>(u.z());
    return (k * ny_ + j) * nx_ + i;
  }

  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double voxel_ = 0, inv_voxel_ = 0, diagonal_ = 0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  // The grid's box, and per face whether some cloud point lies beyond it (outside the grid).
  Eigen::Vector3d box_min_ = Eigen::Vector3d::Zero(), box_max_ = Eigen::Vector3d::Zero();
  bool beyond_min_[3] = {false, false, false}, beyond_max_[3] = {false, false, false};
  // Per voxel, x fastest: the distance from its centre to the nearest occupied voxel's centre
  // (occupied: holding a cloud point), rounded down; +infinity when no point lies in the grid.
  std::vector<float> grid_;
};

}  // namespace roadmap
