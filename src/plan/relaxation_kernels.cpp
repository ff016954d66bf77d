#include "relaxation_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace roadmap::kernels {

// Four sources at a time in GCC vector types: AVX in the avx2 clone, SSE pairs otherwise.
typedef double Vec4 __attribute__((vector_size(32)));

template <class M>
__attribute__((target_clones("avx2", "default"))) void leafWeights(const double* const* soa, const double* cost,
                                                                   uint32_t n, const double* t, double* out) {
  const Vec4 pi = {M_PI, M_PI, M_PI, M_PI}, two_pi = pi + pi;
  for (uint32_t b = 0; b < n; b += 4) {
    Vec4 sum = {0, 0, 0, 0};
    for (int k = 0; k < kFeatureDims; ++k) {
      Vec4 d;
      std::memcpy(&d, soa[k] + b, sizeof d);
      d -= t[k];
      if (M::periodic(k)) {
        d = d > pi ? d - two_pi : d;  // wrapAngle
        d = d <= -pi ? d + two_pi : d;
      }
      sum += d * d;
    }
    for (int i = 0; i < 4; ++i) out[b + i] = cost[b + i] + std::sqrt(sum[i]);
  }
}

// Squared distances from a leaf's box to each target of a group (coordinates by
// dimension, kGroup targets each), vectorized across the targets.
template <class M>
__attribute__((target_clones("avx2", "default"))) void boxGaps(const double* lo, const double* hi,
                                                               const double (*t)[kGroup], double* out) {
  for (int g = 0; g < kGroup; ++g) out[g] = 0;
  for (int k = 0; k < kFeatureDims; ++k)
    for (int g = 0; g < kGroup; ++g) {
      double gap = gapToInterval<M>(k, t[k][g], lo[k], hi[k]);
      out[g] += gap * gap;
    }
}

// One instance of each kernel per metric.
template void leafWeights<AnglesMetric>(const double* const*, const double*, uint32_t, const double*, double*);
template void leafWeights<ActuatorMetric>(const double* const*, const double*, uint32_t, const double*, double*);
template void boxGaps<AnglesMetric>(const double*, const double*, const double (*)[kGroup], double*);
template void boxGaps<ActuatorMetric>(const double*, const double*, const double (*)[kGroup], double*);

}  // namespace roadmap::kernels
