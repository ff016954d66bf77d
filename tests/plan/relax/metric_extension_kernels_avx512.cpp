// The tile kernels of the test's metric for one instruction set, as tile_kernels_avx512.cpp has them
// for the product's metrics (and with its silencing of GCC 12's avx512fintrin.h warnings).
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

#include "metric_extension.h"

namespace roadmap::tile::avx512 {
template const MetricKernels<test_metrics::WeightedBendMetric>& kernels<test_metrics::WeightedBendMetric>();
}  // namespace roadmap::tile::avx512
