#define ROADMAP_TILE_LANES 2
#define ROADMAP_TILE_ISA baseline
#include "tile_kernels_impl.h"

// Every metric of the product (metric.h: kMetrics).
namespace roadmap::tile::baseline {
template const MetricKernels<AnglesMetric>& kernels<AnglesMetric>();
template const MetricKernels<ActuatorMetric>& kernels<ActuatorMetric>();
}  // namespace roadmap::tile::baseline
