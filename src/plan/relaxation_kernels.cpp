#include "relaxation_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace roadmap::kernels {

// Four sources at a time in GCC vector types: AVX in the avx2 clone, SSE pairs otherwise.
typedef double Vec4 __attribute__((vector_size(32)));
#define ROADMAP_LEAF_KERNEL(name, angles)                                                                  \
  __attribute__((target_clones("avx2", "default"))) void name(const double* const* soa, const double* cost, \
                                                              uint32_t n, const double* t, double* out) {  \
    const Vec4 pi = {M_PI, M_PI, M_PI, M_PI}, two_pi = pi + pi;                                             \
    for (uint32_t b = 0; b < n; b += 4) {                                                                   \
      Vec4 sum = {0, 0, 0, 0};                                                                              \
      for (int k = 0; k < 6; ++k) {                                                                         \
        Vec4 d;                                                                                             \
        std::memcpy(&d, soa[k] + b, sizeof d);                                                              \
        d -= t[k];                                                                                          \
        if (angles && (k % 2) == 0) {                                                                       \
          d = d > pi ? d - two_pi : d; /* wrapAngle */                                                      \
          d = d <= -pi ? d + two_pi : d;                                                                    \
        }                                                                                                   \
        sum += d * d;                                                                                       \
      }                                                                                                     \
      for (int i = 0; i < 4; ++i) out[b + i] = cost[b + i] + std::sqrt(sum[i]);                             \
    }                                                                                                       \
  }
ROADMAP_LEAF_KERNEL(leafWeightsAngles, true)
ROADMAP_LEAF_KERNEL(leafWeightsActuator, false)
#undef ROADMAP_LEAF_KERNEL

// Squared distances from a leaf's box to each target of a group (coordinates by
// dimension, kGroup targets each), vectorized across the targets.
#define ROADMAP_BOX_KERNEL(name, angles)                                                                    \
  __attribute__((target_clones("avx2", "default"))) void name(const double* lo, const double* hi,            \
                                                              const double (*t)[kGroup], double* out) {      \
    for (int g = 0; g < kGroup; ++g) out[g] = 0;                                                             \
    for (int k = 0; k < 6; ++k)                                                                              \
      for (int g = 0; g < kGroup; ++g) {                                                                     \
        double x = t[k][g];                                                                                  \
        double gap = std::max(lo[k] - x, 0.0) + std::max(x - hi[k], 0.0);                                    \
        if (angles && (k % 2) == 0) gap = std::min(gap, 2.0 * M_PI - (hi[k] - lo[k]) - gap);                 \
        out[g] += gap * gap;                                                                                 \
      }                                                                                                      \
  }
ROADMAP_BOX_KERNEL(boxGapsAngles, true)
ROADMAP_BOX_KERNEL(boxGapsActuator, false)
#undef ROADMAP_BOX_KERNEL

}  // namespace roadmap::kernels
