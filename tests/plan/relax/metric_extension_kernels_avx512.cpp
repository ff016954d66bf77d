// The tile kernels of the test's metric for one instruction set, as tile_kernels_avx512.cpp has them
// for the product's metrics.
#define ROADMAP_TILE_LANES 8
#define ROADMAP_TILE_ISA avx512
#include "tile_kernels_impl.h"

#include "metric_extension.h"

namespace roadmap::tile::avx512 {
template const MetricKernels<test_metrics::WeightedBendMetric>& kernels<test_metrics::WeightedBendMetric>();
}  // namespace roadmap::tile::avx512
