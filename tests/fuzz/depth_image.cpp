// A depth image (projectDepthImage): the first 40 bytes are its metadata (width and height 1 to 64, the
// encoding, the stride, then fx, fy, cx, cy as doubles of any bits), the rest its pixels. Expected: finite
// points, within the limit, or a SensorError naming a field; nothing read past the input.
// max_len: 16384
#include <cstring>
#include <vector>

#include "roadmap/sensors/depth_image.h"
#include "sensor_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roadmap;
  if (size < 40) return 0;
  sensors::DepthImage im;
  im.width = 1 + data[0] % 64;
  im.height = 1 + data[1] % 64;
  im.encoding = data[2] & 1 ? sensors::DepthEncoding::Float32 : sensors::DepthEncoding::Uint16;
  im.stride = data[3] % 5;  // 0 is refused
  im.depth_scale = data[4] & 2 ? 0.001 : 1e-4 * data[5];
  im.min_depth = data[6] & 4 ? 0.0 : 0.01 * data[7];
  double v[4];
  std::memcpy(v, data + 8, sizeof v);
  im.fx = v[0], im.fy = v[1], im.cx = v[2], im.cy = v[3];
  im.pose.position = Eigen::Vector3d(0.1, -0.2, 0.3);
  const double n = std::sqrt(0.5);
  const double q[4] = {n, 0, n, 0};
  std::memcpy(im.pose.orientation, q, sizeof q);
  const std::vector<uint8_t> pixels(data + 40, data + size);  // an allocation of exactly the pixels
  constexpr size_t kMaxPoints = 2048;
  fuzz::checkDecodedPoints(
      [&] { return sensors::projectDepthImage(im, pixels.data(), pixels.size(), 4096, kMaxPoints); }, kMaxPoints);
  return 0;
}
