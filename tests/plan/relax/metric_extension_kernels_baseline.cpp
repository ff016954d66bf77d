// The tile kernels of the test's metric for one instruction set, as tile_kernels_baseline.cpp has them
// for the product's metrics.
#define ROADMAP_TILE_LANES 2
#define ROADMAP_TILE_ISA baseline
#include "tile_kernels_impl.h"

#include "metric_extension.h"

namespace roadmap::tile::baseline {
template const MetricKernels<test_metrics::WeightedBendMetric>& kernels<test_metrics::WeightedBendMetric>();
}  // namespace roadmap::tile::baseline
