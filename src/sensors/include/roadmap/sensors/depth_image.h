// A depth camera's frame (pinhole model) projected to points in the arm's base frame.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "roadmap/sensors/sensor_pose.h"

namespace roadmap::sensors {

enum class DepthEncoding { Uint16, Float32 };  // little-endian; uint16 units of depth_scale metres, float32 metres

struct DepthImage {
  size_t width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
  DepthEncoding encoding = DepthEncoding::Uint16;
  double depth_scale = 0.001;  // metres per uint16 unit
  double min_depth = 0;        // metres; depths outside [min_depth, max_depth] are dropped
  double max_depth = std::numeric_limits<double>::infinity();
  size_t stride = 1;  // every stride-th pixel of every stride-th row, from (0, 0)
  Pose pose;          // the camera's: x right, y down, z forward
};

size_t bytesPerPixel(DepthEncoding e);

// Pixel (u, v) at depth z > 0 (not 0, NaN or infinite; within range) is the camera point
// ((u - cx) z / fx, (v - cy) z / fy, z), mapped to the base frame by the pose. Row-major, v outer.
// Throws SensorError naming the field at fault: width/height (zero, or more than max_pixels), fx, fy (not
// in [1e-3, 1e7]), cx, cy (not in [-1e7, 1e7]), depth_scale (not in (0, 1]), min_depth/max_depth, stride,
// pose, data (size
// not width * height * bytesPerPixel), points (more than max_points kept).
std::vector<Eigen::Vector3d> projectDepthImage(const DepthImage& image, const uint8_t* data, size_t size,
                                               size_t max_pixels, size_t max_points);

}  // namespace roadmap::sensors
