// PCL's point cloud files (.pcd, versions 0.5 to 0.7): DATA ascii, binary and binary_compressed (LZF).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace roadmap::sensors {

// The x, y, z of every point whose three are finite, in file order, in the file's own frame. Fields x, y, z
// must be of TYPE F, SIZE 4 or 8, COUNT 1; other fields are skipped whatever their SIZE, TYPE and COUNT.
// Throws SensorError naming what is wrong (a header line's keyword, "data", "points"): no x y z, POINTS
// not WIDTH * HEIGHT, more than max_declared points declared, more than max_points kept, data shorter
// than declared (binary data may be followed by bytes PCL too ignores; ascii must hold POINTS lines exactly),
// a corrupt compressed block, an unknown DATA kind. Never reads past `size`.
std::vector<Eigen::Vector3d> parsePcd(const uint8_t* data, size_t size, size_t max_declared, size_t max_points);

}  // namespace roadmap::sensors
