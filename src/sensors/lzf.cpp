#include "roadmap/sensors/lzf.h"

#include <cstring>

namespace roadmap::sensors {

// A control byte below 32 is a run of ctrl + 1 literals; otherwise a back reference of length
// (ctrl >> 5) + 2 (7 + 2 and a further byte when the 3 bits are all set) to offset ((ctrl & 31) << 8 | next) + 1.
bool lzfDecompress(const uint8_t* in, size_t in_size, uint8_t* out, size_t out_size) {
  size_t ip = 0, op = 0;
  while (ip < in_size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const size_t n = ctrl + 1;
      if (n > in_size - ip || n > out_size - op) return false;
      std::memcpy(out + op, in + ip, n);
      ip += n;
      op += n;
      continue;
    }
    size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= in_size) return false;
      len += in[ip++];
    }
    len += 2;
    if (ip >= in_size) return false;
    const size_t back = ((ctrl & 31u) << 8 | in[ip++]) + 1;
    if (back > op || len > out_size - op) return false;
    const uint8_t* ref = out + op - back;
    uint8_t* dst = out + op;
    if (back >= len) {
      std::memcpy(dst, ref, len);
    } else {
      for (size_t k = 0; k < len; ++k) dst[k] = ref[k];  // overlapping: a repeated run
    }
    op += len;
  }
  return op == out_size;
}

}  // namespace roadmap::sensors
