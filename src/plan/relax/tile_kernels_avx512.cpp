#define ROADMAP_TILE_LANES 8
#define ROADMAP_TILE_KERNELS kKernelsAvx512
#define ROADMAP_TILE_ISA "avx512"
#include "tile_kernels_impl.h"
