#include "roadmap/depth_image.h"

#include <cmath>
#include <cstring>
#include <string>

#include "roadmap/sensor_error.h"

namespace roadmap::sensors {

using K = SensorError::Kind;

size_t bytesPerPixel(DepthEncoding e) { return e == DepthEncoding::Uint16 ? 2 : 4; }

namespace {

void positiveFinite(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0)) throw SensorError(K::Invalid, name, std::string(name) + " must be a positive finite number");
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
    throw SensorError(K::TooLarge, "width", "the image has " + std::to_string(im.width) + " x " + std::to_string(im.height) +
                                                " pixels, at most " + std::to_string(max_pixels) + " are accepted");
  positiveFinite(im.fx, "fx");
  positiveFinite(im.fy, "fy");
  if (!std::isfinite(im.cx)) throw SensorError(K::Invalid, "cx", "cx must be a finite number");
  if (!std::isfinite(im.cy)) throw SensorError(K::Invalid, "cy", "cy must be a finite number");
  if (im.encoding == DepthEncoding::Uint16) positiveFinite(im.depth_scale, "depth_scale");
  if (!(std::isfinite(im.min_depth) && im.min_depth >= 0))
    throw SensorError(K::Invalid, "min_depth", "min_depth must be a finite number >= 0");
  if (!(im.max_depth > im.min_depth)) throw SensorError(K::Invalid, "max_depth", "max_depth must be greater than min_depth");
  if (im.stride == 0 || im.stride > 1024) throw SensorError(K::Invalid, "stride", "stride must be an integer in [1, 1024]");
  const Eigen::Isometry3d pose = checkPose(im.pose);
  const size_t bpp = bytesPerPixel(im.encoding);
  const size_t expected = im.width * im.height * bpp;
  if (size != expected)
    throw SensorError(K::Invalid, "data", "data holds " + std::to_string(size) + " bytes, width * height * " +
                                              std::to_string(bpp) + " is " + std::to_string(expected));
  const Eigen::Matrix3d r = pose.linear();
  const Eigen::Vector3d t = pose.translation();
  std::vector<Eigen::Vector3d> out;
  out.reserve(((im.width + im.stride - 1) / im.stride) * ((im.height + im.stride - 1) / im.stride));
  for (size_t v = 0; v < im.height; v += im.stride) {
    const uint8_t* row = data + v * im.width * bpp;
    const double dv = static_cast<double>(v) - im.cy;
    for (size_t u = 0; u < im.width; u += im.stride) {
      const double z = depthAt(row + u * bpp, im.encoding, im.depth_scale);
      if (!(z > 0) || z < im.min_depth || z > im.max_depth) continue;  // 0 and NaN: no return
      if (out.size() == max_points)
        throw SensorError(K::TooLarge, "points", "the image projects to more than " + std::to_string(max_points) + " points");
      const Eigen::Vector3d c((static_cast<double>(u) - im.cx) * z / im.fx, dv * z / im.fy, z);
      out.push_back(r * c + t);
    }
  }
  return out;
}

}  // namespace roadmap::sensors
