// Vector kernels of the tiled layered relaxation. A tile is kTile targets held in
// vector lanes; a kernel runs over a block of sources, one source per step, and
// keeps per lane the smallest cost(u) + w(u, t) with ties to the lowest source id.
// Each weight is computed with the operations of edgeWeight in the same order
// (subtract, wrap, square, add k = 0..5, sqrt, add the cost), so it is bit-identical
// to the scalar reference. Compiled once per instruction set (AVX-512, AVX2,
// baseline) and per metric; kernelsFor<M>() picks the instruction set at run time. Stateless and thread-safe.
#pragma once

#include <cstdint>

#include "roadmap/core/metric.h"

namespace roadmap::tile {

constexpr int kTile = 16;        // targets per tile
constexpr uint32_t kBlock = 32;  // sources per block (a multiple of kTile)

// A tile's targets, coordinates by dimension; lanes past the tile's size repeat its last target.
struct alignas(64) TileTargets {
  double t[6][kTile];
  double best[kTile];
  int64_t pred[kTile];    // source id of best, -1 while best is +inf
  uint64_t steps[kTile];  // the six actuator grid indices, one byte each (bytes 6, 7 zero)
  float tf[6][kTile];     // t rounded to float, for the screen
};

// Sources of a layer in tile order, coordinates by dimension.
struct SourceArrays {
  const double* s[6];
  const double* cost;
  const int64_t* id;      // index in the source layer (ties go to the lowest)
  const uint64_t* steps;  // packed like TileTargets::steps; may be null without max_step
  const float* sf[6];     // s rounded to float, for the screen
  const float* cost_f;    // cost rounded to float
  // Bound on |float distance - double distance| for every pair of the layer (see screenSlack).
  double slack;
};

// Boxes of source blocks, coordinates by dimension, padded to a multiple of 8 blocks.
struct BlockArrays {
  const double* lo[6];
  const double* hi[6];
  const double* min_cost;
};

// The kernels of one metric M (metric.h) for one instruction set. M::periodic(k) is a
// compile-time constant in them, so each metric gets its own code.
template <class M>
struct MetricKernels {
  // Relaxes the tile's lanes over sources [begin, end). With max_step >= 0 a pair
  // counts only if every grid index differs by at most max_step.
  void (*relax)(TileTargets&, const SourceArrays&, uint32_t begin, uint32_t end, int max_step);
  // out[b] = min cost of block b + distance between its box and [lo, hi] (a lower
  // bound of every weight of the pair, up to rounding), for b < count.
  void (*bounds)(const BlockArrays&, uint32_t count, const double* lo, const double* hi, double* out);
  // Whether some lane may improve on the block with box [lo, hi] and the given min cost.
  bool (*may_improve)(const TileTargets&, const double* lo, const double* hi, double min_cost);
  // The all-pairs reference: every source of [begin, end) against every lane, no screen.
  // Sources must come in increasing id order (a tie keeps the first, the lowest id).
  void (*all_pairs)(TileTargets&, const SourceArrays&, uint32_t begin, uint32_t end, int max_step);
};

// One kernel table per instruction set and metric, defined in tile_kernels_impl.h and
// instantiated explicitly, for every metric of the product, in tile_kernels_<isa>.cpp.
namespace avx512 {
template <class M>
const MetricKernels<M>& kernels();
}
namespace avx2 {
template <class M>
const MetricKernels<M>& kernels();
}
namespace baseline {
template <class M>
const MetricKernels<M>& kernels();
}

enum class Isa { Avx512, Avx2, Baseline };
Isa isaOfThisCpu();  // the best of the three this CPU runs, found once

// M's kernels for the instruction set of this CPU.
template <class M>
const MetricKernels<M>& kernelsFor() {
  switch (isaOfThisCpu()) {
    case Isa::Avx512:
      return avx512::kernels<M>();
    case Isa::Avx2:
      return avx2::kernels<M>();
    case Isa::Baseline:
      break;
  }
  return baseline::kernels<M>();
}

}  // namespace roadmap::tile
