#define ROADMAP_TILE_LANES 2
#define ROADMAP_TILE_KERNELS kKernelsBaseline
#define ROADMAP_TILE_ISA "baseline"
#include "tile_kernels_impl.h"
