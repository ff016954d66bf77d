#define ROADMAP_TILE_LANES 4
#define ROADMAP_TILE_ISA avx2
#include "tile_kernels_impl.h"

// Every metric of the product (metric.h: kMetrics).
namespace roadmap::tile::avx2 {
template const MetricKernels<AnglesMetric>& kernels<AnglesMetric>();
template const MetricKernels<ActuatorMetric>& kernels<ActuatorMetric>();
}  // namespace roadmap::tile::avx2
