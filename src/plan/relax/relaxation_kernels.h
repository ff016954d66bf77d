// Vector kernels of the layered relaxation, one instance per metric (metric.h). Each has an
// AVX2 clone chosen at run time and a baseline one; lane by lane they perform the operations
// of edgeWeight<M> and gapToInterval<M> in the same order, so every value is bit-identical to
// the scalar code's. Private to the plan layer.
#pragma once

#include <cstdint>

#include "roadmap/core/metric.h"

namespace roadmap::kernels {

constexpr uint32_t kLane = 8;  // arrays passed in are padded by this many entries

// out[i] = cost[i] + w(source i, t) for i < n (rounded up to a multiple of 4; the padding is
// read and the extra results are to be ignored), over the first dims coordinates (2, 4, ...,
// 2 kMaxSections; std::invalid_argument otherwise). soa[k] is coordinate k of the sources.
template <class M>
void leafWeights(const double* const* soa, const double* cost, uint32_t n, const double* t, double* out, int dims);

}  // namespace roadmap::kernels
