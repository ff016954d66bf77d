// The tile kernels of the test's metric for one instruction set, as tile_kernels_avx2.cpp has them
// for the product's metrics.
#define ROADMAP_TILE_LANES 4
#define ROADMAP_TILE_ISA avx2
#include "tile_kernels_impl.h"

#include "metric_extension.h"

namespace roadmap::tile::avx2 {
template const MetricKernels<test_metrics::WeightedBendMetric>& kernels<test_metrics::WeightedBendMetric>();
}  // namespace roadmap::tile::avx2
