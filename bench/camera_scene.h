// A depth-camera-like point cloud: a table top with boxes, a cylinder and a sphere on it within the
// arm's reach, seen by a 640x480 pinhole camera above and beside the arm (each pixel's ray cast to
// the first surface, hits kept, depth noise added, evenly subsampled to a point budget).
// Deterministic for a seed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace roadmap::bench {

struct CameraScene {
  std::vector<Eigen::Vector3d> points;
  double point_radius = 0;  // each point's ball: about the pixel footprint at the far table edge
  size_t hits = 0;          // pixels whose ray met a surface, before subsampling
  std::string description;  // the objects, for the report
};

// max_points 0: every hit.
CameraScene cameraScene(uint64_t seed, size_t max_points);

}  // namespace roadmap::bench
