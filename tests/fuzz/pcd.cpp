// A PCD file (parsePcd): any bytes, with small limits. Expected: the finite points, at most the limit of
// them, or a SensorError naming a field; nothing read past the input (AddressSanitizer sees the copy's end).
// max_len: 16384
#include <cmath>
#include <vector>

#include "fuzz_support.h"
#include "roadmap/pcd.h"
#include "roadmap/sensor_error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roadmap;
  const std::vector<uint8_t> copy(data, data + size);  // an allocation of exactly `size`
  constexpr size_t kMaxDeclared = 1 << 16, kMaxPoints = 4096;
  try {
    const std::vector<Eigen::Vector3d> pts = sensors::parsePcd(copy.data(), copy.size(), kMaxDeclared, kMaxPoints);
    if (pts.size() > kMaxPoints) fuzz::finding("more points than the limit");
    for (const Eigen::Vector3d& p : pts)
      if (!p.allFinite()) fuzz::finding("a point that is not finite");
  } catch (const sensors::SensorError& e) {
    if (e.field.empty()) fuzz::finding("a SensorError naming no field");
  } catch (const std::exception& e) {
    fuzz::finding(std::string("not a SensorError: ") + e.what());
  }
  return 0;
}
