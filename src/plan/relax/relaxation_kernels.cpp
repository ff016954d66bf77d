#include "relaxation_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "roadmap/relax/layered_relaxation.h"

namespace roadmap::kernels {

// Four sources at a time in GCC vector types: AVX in the avx2 clone, SSE pairs otherwise.
typedef double Vec4 __attribute__((vector_size(32)));

// clang (the fuzz build, docs/fuzzing.md) clones no templates: it builds the default only.
#if defined(__clang__)
#define ROADMAP_AVX2_CLONE
#else
#define ROADMAP_AVX2_CLONE __attribute__((target_clones("avx2", "default")))
#endif

// The body of leafWeights for D coordinates, inlined into each of its clones.
template <class M, int D>
__attribute__((always_inline)) inline void weightsOf(const double* const* soa, const double* cost, uint32_t n,
                                                     const double* t, double* out) {
  const Vec4 pi = {M_PI, M_PI, M_PI, M_PI}, two_pi = pi + pi;
  for (uint32_t b = 0; b < n; b += 4) {
    Vec4 sum = {0, 0, 0, 0};
    for (int k = 0; k < D; ++k) {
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

template <class M>
ROADMAP_AVX2_CLONE void leafWeights(const double* const* soa, const double* cost, uint32_t n, const double* t,
                                    double* out, int dims) {
  switch (dims) {
    case 2:
      return weightsOf<M, 2>(soa, cost, n, t, out);
    case 4:
      return weightsOf<M, 4>(soa, cost, n, t, out);
    case 6:
      return weightsOf<M, 6>(soa, cost, n, t, out);
    case 8:
      return weightsOf<M, 8>(soa, cost, n, t, out);
    case 10:
      return weightsOf<M, 10>(soa, cost, n, t, out);
  }
  withFeatureDims(dims, [](auto) {});  // throws: dims is none of the above
}

// One instance per metric of the product (metric.h: kMetrics).
template void leafWeights<AnglesMetric>(const double* const*, const double*, uint32_t, const double*, double*, int);
template void leafWeights<ActuatorMetric>(const double* const*, const double*, uint32_t, const double*, double*, int);

}  // namespace roadmap::kernels
