// GCC 12's avx512fintrin.h makes _mm512_undefined_pd() from a self-initialised variable, and its own
// -Wuninitialized then flags every inlined intrinsic built on it (sqrt, min, max). Silenced for that
// header's lines only: the kernels' code is still checked.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

#define ROADMAP_TILE_LANES 8
#define ROADMAP_TILE_ISA avx512
#include "tile_kernels_impl.h"

// Every metric of the product (metric.h: kMetrics).
namespace roadmap::tile::avx512 {
template const MetricKernels<AnglesMetric>& kernels<AnglesMetric>();
template const MetricKernels<ActuatorMetric>& kernels<ActuatorMetric>();
}  // namespace roadmap::tile::avx512
