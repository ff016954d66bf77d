// A PCD file (parsePcd): any bytes, with small limits. Expected: the finite points, at most the limit of
// them, or a SensorError naming a field; nothing read past the input (AddressSanitizer sees the copy's end).
// max_len: 16384
#include <cmath>
#include <vector>

#include "roadmap/sensors/pcd.h"
#include "sensor_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace roadmap;
  const std::vector<uint8_t> copy(data, data + size);  // an allocation of exactly `size`
  constexpr size_t kMaxDeclared = 1 << 16, kMaxPoints = 4096;
  fuzz::checkDecodedPoints([&] { return sensors::parsePcd(copy.data(), copy.size(), kMaxDeclared, kMaxPoints); },
                           kMaxPoints);
  return 0;
}
