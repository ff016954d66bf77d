#define ROADMAP_TILE_LANES 8
#define ROADMAP_TILE_ISA avx512
#include "tile_kernels_impl.h"

// Every metric of the product (metric.h: kMetrics).
namespace roadmap::tile::avx512 {
template const MetricKernels<AnglesMetric>& kernels<AnglesMetric>();
template const MetricKernels<ActuatorMetric>& kernels<ActuatorMetric>();
}  // namespace roadmap::tile::avx512
