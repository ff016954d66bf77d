// Vector kernels of the tiled layered relaxation. A tile is kTile targets held in
// vector lanes; a kernel runs over a block of sources, one source per step, and
// keeps per lane the smallest cost(u) + w(u, t) with ties to the lowest source id.
// Each weight is computed with the operations of edgeWeight in the same order
// (subtract, wrap, square, add k = 0..D-1, sqrt, add the cost), so it is bit-identical
// to the scalar reference. Compiled once per instruction set (AVX-512, AVX2,
// baseline), per metric and per feature dimension D = 2, 4, ..., 2 kMaxSections;
// kernelsFor<M>() picks the instruction set at run time. Stateless and thread-safe.
#pragma once

#include <cstdint>

#include "roadmap/core/metric.h"

namespace roadmap::tile {

constexpr int kTile = 16;        // targets per tile
constexpr uint32_t kBlock = 32;  // sources per block (a multiple of kTile)

// The actuator grid indices of a point, one byte each, 8 to a word: word w holds indices
// 8w .. 8w + 7, zero past the dimension. A D-dimensional kernel reads stepWords(D) words.
constexpr int kStepWords = (kMaxFeatureDims + 7) / 8;
constexpr int stepWords(int dims) { return (dims + 7) / 8; }

// A tile's targets, coordinates by dimension; lanes past the tile's size repeat its last target.
// A D-dimensional kernel reads the first D coordinates.
struct alignas(64) TileTargets {
  double t[kMaxFeatureDims][kTile];
  double best[kTile];
  int64_t pred[kTile];                // source id of best, -1 while best is +inf
  uint64_t steps[kStepWords][kTile];  // the grid indices, packed in words
  float tf[kMaxFeatureDims][kTile];   // t rounded to float, for the screen
};

// Sources of a layer in tile order, coordinates by dimension.
struct SourceArrays {
  const double* s[kMaxFeatureDims];
  const double* cost;
  const int64_t* id;                  // index in the source layer (ties go to the lowest)
  const uint64_t* steps[kStepWords];  // packed like TileTargets::steps; may be null without max_step
  const float* sf[kMaxFeatureDims];   // s rounded to float, for the screen
  const float* cost_f;                // cost rounded to float
  // Bound on |float distance - double distance| for every pair of the layer (see screenSlack).
  double slack;
};

// Boxes of source blocks, coordinates by dimension, padded to a multiple of 8 blocks.
struct BlockArrays {
  const double* lo[kMaxFeatureDims];
  const double* hi[kMaxFeatureDims];
  const double* min_cost;
};

// The kernels of one metric for one instruction set and one feature dimension D.
struct DimKernels {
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

// The kernels of one metric M (metric.h) for one instruction set, per dimension. M::periodic(k)
// and D are compile-time constants in them, so each metric and dimension gets its own code.
template <class M>
struct MetricKernels {
  DimKernels by_sections[kMaxSections];  // [n - 1]: D = 2n

  // dims: 2, 4, ..., 2 kMaxSections (the callers check it, withFeatureDims).
  const DimKernels& forDims(int dims) const { return by_sections[dims / 2 - 1]; }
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
