#define ROADMAP_TILE_LANES 4
#define ROADMAP_TILE_KERNELS kKernelsAvx2
#define ROADMAP_TILE_ISA "avx2"
#include "tile_kernels_impl.h"
