#include "roadmap/sensors/depth_image.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

#include "roadmap/sensors/sensor_error.h"

namespace roadmap::sensors {

using K = SensorError::Kind;

size_t bytesPerPixel(DepthEncoding e) { return e == DepthEncoding::Uint16 ? 2 : 4; }

namespace {

std::string shortNumber(double v) {
  char out[32];
  std::snprintf(out, sizeof out, "%g", v);
  return out;
}

// The bounds keep every projected coordinate finite (at most 2e7 * 3.4e38 / 1e-3 before the pose).
void within(double v, double lo, double hi, const char* name) {
  if (!(v >= lo && v <= hi))
    throw SensorError(
        K::Invalid, name,
        std::string(name) + " must be a finite number in [" + shortNumber(lo) + ", " + shortNumber(hi) + "]");
}

// Little-endian on any host.
inline double depthAt(const uint8_t* p, DepthEncoding e, double scale) {
  if (e == DepthEncoding::Uint16) return (p[0] | p[1] << 8) * scale;
  const uint32_t bits = uint32_t{p[0]} | uint32_t{p[1]} << 8 | uint32_t{p[2]} << 16 | uint32_t{p[3]} << 24;
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

}  // namespace

std::vector<Eigen::Vector3d> projectDepthImage(const DepthImage& im, const uint8_t* data, size_t size,
                                               size_t max_pixels, size_t max_points) {
  if (im.width == 0 || im.height == 0) throw SensorError(K::Invalid, "width", "width and height must be positive");
  if (im.width > max_pixels || im.height > max_pixels / im.width)
    throw SensorError(K::TooLarge, "width",
                      "the image has " + std::to_string(im.width) + " x " + std::to_string(im.height) +
                          " pixels, at most " + std::to_string(max_pixels) + " are accepted");
  within(im.fx, 1e-3, 1e7, "fx");
  within(im.fy, 1e-3, 1e7, "fy");
  within(im.cx, -1e7, 1e7, "cx");
  within(im.cy, -1e7, 1e7, "cy");
  if (im.encoding == DepthEncoding::Uint16 && !(im.depth_scale > 0 && im.depth_scale <= 1))
    throw SensorError(K::Invalid, "depth_scale", "depth_scale must be a number in (0, 1] (metres per unit)");
  if (!(std::isfinite(im.min_depth) && im.min_depth >= 0))
    throw SensorError(K::Invalid, "min_depth", "min_depth must be a finite number >= 0");
  if (!(im.max_depth > im.min_depth))
    throw SensorError(K::Invalid, "max_depth", "max_depth must be greater than min_depth");
  if (im.stride == 0 || im.stride > 1024)
    throw SensorError(K::Invalid, "stride", "stride must be an integer in [1, 1024]");
  const Eigen::Isometry3d pose = checkPose(im.pose);
  const size_t bpp = bytesPerPixel(im.encoding);
  const size_t expected = im.width * im.height * bpp;
  if (size != expected)
    throw SensorError(K::Invalid, "data",
                      "data holds " + std::to_string(size) + " bytes, width * height * " + std::to_string(bpp) +
                          " is " + std::to_string(expected));
  constexpr double kHuge = std::numeric_limits<double>::infinity();
  const Eigen::Matrix3d r = pose.linear();
  const Eigen::Vector3d t = pose.translation();
  std::vector<Eigen::Vector3d> out;
  out.reserve(((im.width + im.stride - 1) / im.stride) * ((im.height + im.stride - 1) / im.stride));
  for (size_t v = 0; v < im.height; v += im.stride) {
    const uint8_t* row = data + v * im.width * bpp;
    const double dv = static_cast<double>(v) - im.cy;
    for (size_t u = 0; u < im.width; u += im.stride) {
      const double z = depthAt(row + u * bpp, im.encoding, im.depth_scale);
      if (!(z > 0 && z < kHuge) || z < im.min_depth || z > im.max_depth) continue;  // 0, NaN, infinity: no return
      if (out.size() == max_points)
        throw SensorError(K::TooLarge, "points",
                          "the image projects to more than " + std::to_string(max_points) + " points");
      const Eigen::Vector3d c((static_cast<double>(u) - im.cx) * z / im.fx, dv * z / im.fy, z);
      out.push_back(r * c + t);
    }
  }
  return out;
}

}  // namespace roadmap::sensors
