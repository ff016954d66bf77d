// Voxel downsampling of point clouds on input (docs/spec.md 12.2, docs/obstacles.md). Pure; thread-safe.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace roadmap {

// One point per occupied voxel of edge `voxel` (world-aligned: the voxel of p is floor(p / voxel)
// per axis): the input point nearest the voxel's centre, the first in input order on a tie. The
// kept points are a subset of the input, in input order. Precondition: voxel > 0 and finite.
std::vector<Eigen::Vector3d> downsampleToVoxels(std::vector<Eigen::Vector3d> points, double voxel);

// The points without exact repeats (equal coordinates; -0 equals 0): the first of each kept, in input
// order. The same cloud as an obstacle (a point twice is one point), at the cost of one point each.
std::vector<Eigen::Vector3d> withoutDuplicates(std::vector<Eigen::Vector3d> points);

}  // namespace roadmap
