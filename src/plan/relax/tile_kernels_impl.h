// The body of the tile kernels, included by one translation unit per instruction set.
// That unit defines ROADMAP_TILE_LANES (doubles per vector register) and ROADMAP_TILE_ISA (the
// namespace of its tables: avx512, avx2 or baseline), is compiled with the matching -m flags,
// and instantiates ROADMAP_TILE_ISA::kernels<M>() explicitly for every metric M it serves (which
// builds the kernels of every dimension). The kernels are templates over M and the dimension D.
#include <immintrin.h>

#include <cmath>
#include <cstring>
#include <utility>

#include "tile_kernels.h"

namespace roadmap::tile {
namespace {

constexpr int kLanes = ROADMAP_TILE_LANES;
constexpr int kVectors = kTile / kLanes;
typedef double V __attribute__((vector_size(8 * kLanes)));
typedef int64_t I __attribute__((vector_size(8 * kLanes)));
typedef int8_t B __attribute__((vector_size(8 * kLanes)));

inline V sqrtV(V x) {
#if ROADMAP_TILE_LANES == 8
  return (V)_mm512_sqrt_pd((__m512d)x);
#elif ROADMAP_TILE_LANES == 4
  return (V)_mm256_sqrt_pd((__m256d)x);
#else
  return (V)_mm_sqrt_pd((__m128d)x);
#endif
}
inline bool anyLane(I m) {
#if ROADMAP_TILE_LANES == 8
  return _mm512_test_epi64_mask((__m512i)m, (__m512i)m) != 0;
#elif ROADMAP_TILE_LANES == 4
  return !_mm256_testz_si256((__m256i)m, (__m256i)m);
#else
  return _mm_movemask_pd((__m128d)m) != 0;
#endif
}
inline V splat(double x) { return V{} + x; }
inline V absV(V x) { return (V)((I)x & (I{} + INT64_MAX)); }
// minV(a, b) is a < b ? a : b and maxV(a, b) is a > b ? a : b, NaN-free inputs.
inline V minV(V a, V b) {
#if ROADMAP_TILE_LANES == 8
  return (V)_mm512_min_pd((__m512d)a, (__m512d)b);
#elif ROADMAP_TILE_LANES == 4
  return (V)_mm256_min_pd((__m256d)a, (__m256d)b);
#else
  return (V)_mm_min_pd((__m128d)a, (__m128d)b);
#endif
}
inline V maxV(V a, V b) {
#if ROADMAP_TILE_LANES == 8
  return (V)_mm512_max_pd((__m512d)a, (__m512d)b);
#elif ROADMAP_TILE_LANES == 4
  return (V)_mm256_max_pd((__m256d)a, (__m256d)b);
#else
  return (V)_mm_max_pd((__m128d)a, (__m128d)b);
#endif
}
template <typename T, typename S>
inline T load(const S* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
template <typename T, typename S>
inline void store(S* p, const T& v) {
  std::memcpy(p, &v, sizeof v);
}

// Bit k set when M's coordinate k is periodic: evaluated at compile time, so that the traits'
// functions are never emitted here (this unit is compiled for one instruction set).
template <class M>
constexpr unsigned kPeriodic = [] {
  unsigned mask = 0;
  for (int k = 0; k < kMaxFeatureDims; ++k)
    if (M::periodic(k)) mask |= 1u << k;
  return mask;
}();
template <class M>
constexpr bool periodic(int k) {
  return (kPeriodic<M> >> k) & 1u;
}

// Squared distance from a source to the targets of one vector, as edgeWeight computes
// it. A wrapped difference has the magnitude min(|d|, 2 pi - |d|) exactly: wrapAngle
// adds or subtracts 2 pi, and rounding is symmetric. The loops over k unroll, so the
// periodic<M>(k) tests fold away.
template <class M, int D>
inline V squaredDistance(const V (&t)[D], const double* const* s, uint32_t j) {
  const V two_pi = splat(2.0 * M_PI);
  V sum = {};
  for (int k = 0; k < D; ++k) {
    V d = t[k] - s[k][j];
    if (periodic<M>(k)) {
      V e = absV(d);
      d = minV(e, two_pi - e);
    }
    sum = k == 0 ? d * d : sum + d * d;
  }
  return sum;
}

// Lanes whose grid indices differ from source j's by more than max_step somewhere.
template <int W>
inline I outsideSteps(const I (&tsteps)[W], const uint64_t* const* ssteps, uint32_t j, int max_step) {
  I outside = {};
  for (int w = 0; w < W; ++w) {
    B diff = (B)tsteps[w] - (B)(I{} + (int64_t)ssteps[w][j]);
    B mag = diff < 0 ? -diff : diff;
    B over = mag > (int8_t)max_step;
    outside = w == 0 ? (I)over != 0 : outside | ((I)over != 0);
  }
  return outside;
}

// The float screen. A source is skipped for a lane when its float squared distance exceeds
// (reach - cost)^2 with reach = best + slack + 16 u (best + 1), u = 2^-24, all in float:
// the float distance then exceeds the double one's possible values by more than every
// rounding involved (the features', the wrap's, the sum's, the costs'), so the exact
// double weight is above best, ties excluded (the sum's D roundings and the others cost at
// most (D + 3) / 2 u of the reach, within 16 u up to D = 2 kMaxSections = 10; the features'
// are screenSlack's). The double weight is computed only for the sources that pass in some lane.
static_assert(kMaxFeatureDims <= 10, "the screen's 16 u covers the float sum of at most 10 squares");
constexpr int kFLanes = 2 * kLanes;
constexpr int kFVectors = kTile / kFLanes;
typedef float F __attribute__((vector_size(4 * kFLanes)));
typedef int32_t FI __attribute__((vector_size(4 * kFLanes)));
typedef float FH __attribute__((vector_size(4 * kLanes)));
constexpr double kFloatUnit = 0x1.0p-24;

inline F absF(F x) { return (F)((FI)x & (FI{} + INT32_MAX)); }
inline F minF(F a, F b) { return a < b ? a : b; }
// Any float lane set: on two-double vectors a test of the 64-bit lanes' sign bits would miss lanes 0 and 2.
inline bool anyLaneF(FI m) {
#if ROADMAP_TILE_LANES == 2
  return _mm_movemask_ps((__m128)m) != 0;
#else
  return anyLane((I)m);
#endif
}

// a * b + c; in one rounding where the instruction set has it (the screen's error bound
// counts two roundings, so either is covered).
inline F fmaF(F a, F b, F c) {
#if ROADMAP_TILE_LANES == 8
  return (F)_mm512_fmadd_ps((__m512)a, (__m512)b, (__m512)c);
#elif ROADMAP_TILE_LANES == 4
  return (F)_mm256_fmadd_ps((__m256)a, (__m256)b, (__m256)c);
#else
  return a * b + c;
#endif
}

// Half the differences as -(s * 1) + t on the multiply-add units (exact, the same value as
// t - s), half on the adders, so that both kinds of unit share the work.
template <class M, int D>
inline F squaredDistanceF(const F (&t)[D], const float* const* s, uint32_t j) {
  const F two_pi = F{} + static_cast<float>(2.0 * M_PI), minus_one = F{} - 1.0f;
  F sum = {};
  for (int k = 0; k < D; ++k) {
    F d = (k % 2) == 0 ? t[k] - s[k][j] : fmaF(F{} + s[k][j], minus_one, t[k]);
    if (periodic<M>(k)) {
      F e = absF(d);
      d = minF(e, two_pi - e);
    }
    sum = k == 0 ? d * d : fmaF(d, d, sum);
  }
  return sum;
}

// reach of every lane as floats, rounded up: (float)x * (1 + 4u) >= x.
inline void screenReach(const V* best, double slack, F* reach) {
  float r[kTile];
  for (int v = 0; v < kVectors; ++v) {
    const V x = best[v] + slack + 16 * kFloatUnit * (best[v] + 1.0);
    const FH h = __builtin_convertvector(x, FH);
    std::memcpy(r + v * kLanes, &h, sizeof h);
  }
  for (int v = 0; v < kFVectors; ++v) reach[v] = load<F>(r + v * kFLanes) * static_cast<float>(1 + 4 * kFloatUnit);
}

// Loads the tile's coordinates, bests, predecessors and (kSteps) grid indices into vectors.
template <int D, bool kSteps>
inline void loadLanes(const TileTargets& T, V (&t)[kVectors][D], V* best, I* pred, I (&steps)[kVectors][stepWords(D)]) {
  for (int v = 0; v < kVectors; ++v) {
    for (int k = 0; k < D; ++k) t[v][k] = load<V>(T.t[k] + v * kLanes);
    best[v] = load<V>(T.best + v * kLanes);
    pred[v] = load<I>(T.pred + v * kLanes);
    for (int w = 0; w < stepWords(D) && kSteps; ++w)
      steps[v][w] = load<I>(reinterpret_cast<const int64_t*>(T.steps[w]) + v * kLanes);
  }
}

template <class M, int D, bool kSteps>
void relaxRun(TileTargets& T, const SourceArrays& S, uint32_t begin, uint32_t end, int max_step) {
  V t[kVectors][D], best[kVectors];
  I pred[kVectors], steps[kVectors][stepWords(D)];
  F tf[kFVectors][D], reach[kFVectors];
  loadLanes<D, kSteps>(T, t, best, pred, steps);
  for (int v = 0; v < kFVectors; ++v)
    for (int k = 0; k < D; ++k) tf[v][k] = load<F>(T.tf[k] + v * kFLanes);
  screenReach(best, S.slack, reach);
  for (uint32_t j = begin; j < end; ++j) {
    FI maybe = {};
    for (int v = 0; v < kFVectors; ++v) {
      const F r = reach[v] - S.cost_f[j];
      maybe |= squaredDistanceF<M, D>(tf[v], S.sf, j) <= r * r;
    }
    if (!anyLaneF(maybe)) continue;
    const double c = S.cost[j];
    const int64_t id = S.id[j];
    for (int v = 0; v < kVectors; ++v) {
      V w = c + sqrtV(squaredDistance<M, D>(t[v], S.s, j));
      I better = (w < best[v]) | ((w == best[v]) & (id < pred[v]));
      if (kSteps) better &= ~outsideSteps(steps[v], S.steps, j, max_step);
      best[v] = better ? w : best[v];
      pred[v] = better ? I{} + id : pred[v];
    }
    screenReach(best, S.slack, reach);
  }
  for (int v = 0; v < kVectors; ++v) {
    store(T.best + v * kLanes, best[v]);
    store(T.pred + v * kLanes, pred[v]);
  }
}

template <class M, int D>
void relax(TileTargets& T, const SourceArrays& S, uint32_t begin, uint32_t end, int max_step) {
  if (max_step >= 0)
    relaxRun<M, D, true>(T, S, begin, end, max_step);
  else
    relaxRun<M, D, false>(T, S, begin, end, max_step);
}

// relaxRun without the screen and with a strict comparison (sources in increasing id order):
// every pair is computed, so that the reference shows what the pruning buys.
template <class M, int D, bool kSteps>
void allPairsRun(TileTargets& T, const SourceArrays& S, uint32_t begin, uint32_t end, int max_step) {
  V t[kVectors][D], best[kVectors];
  I pred[kVectors], steps[kVectors][stepWords(D)];
  loadLanes<D, kSteps>(T, t, best, pred, steps);
  for (uint32_t j = begin; j < end; ++j) {
    const double c = S.cost[j];
    const int64_t id = S.id[j];
    for (int v = 0; v < kVectors; ++v) {
      V w = c + sqrtV(squaredDistance<M, D>(t[v], S.s, j));
      I better = w < best[v];
      if (kSteps) better &= ~outsideSteps(steps[v], S.steps, j, max_step);
      best[v] = better ? w : best[v];
      pred[v] = better ? I{} + id : pred[v];
    }
  }
  for (int v = 0; v < kVectors; ++v) {
    store(T.best + v * kLanes, best[v]);
    store(T.pred + v * kLanes, pred[v]);
  }
}

template <class M, int D>
void allPairs(TileTargets& T, const SourceArrays& S, uint32_t begin, uint32_t end, int max_step) {
  if (max_step >= 0)
    allPairsRun<M, D, true>(T, S, begin, end, max_step);
  else
    allPairsRun<M, D, false>(T, S, begin, end, max_step);
}

// Whether some lane's bound on the block (its min cost plus the distance from the lane's
// target to the block's box) is not beyond the lane's best. Angles as in lowerBound of the
// k-d search: outside [lo, hi] a periodic theta reaches the box at g or 2 pi - (hi - lo) - g.
template <class M, int D>
bool mayImprove(const TileTargets& T, const double* lo, const double* hi, double min_cost) {
  I open = {};
  for (int v = 0; v < kVectors; ++v) {
    V sum = {};
    for (int k = 0; k < D; ++k) {
      const V x = load<V>(T.t[k] + v * kLanes);
      V g = maxV(lo[k] - x, V{}) + maxV(x - hi[k], V{});
      if (periodic<M>(k)) g = minV(g, (2.0 * M_PI - (hi[k] - lo[k])) - g);
      sum += g * g;
    }
    const V best = load<V>(T.best + v * kLanes);
    const V r = best + 1e-12 * (best + 1.0) - min_cost;
    open |= (r >= 0) & (sum <= r * r);
  }
  return anyLane(open);
}

// Box-to-box distance: per dimension the gap between the intervals; a periodic theta may
// also close the gap the other way round, 2 pi minus the span of both intervals.
template <class M, int D>
void bounds(const BlockArrays& A, uint32_t count, const double* lo, const double* hi, double* out) {
  for (uint32_t b = 0; b < count; b += kLanes) {
    V sum = {};
    for (int k = 0; k < D; ++k) {
      V blo = load<V>(A.lo[k] + b), bhi = load<V>(A.hi[k] + b);
      V g = maxV(maxV(blo - hi[k], lo[k] - bhi), V{});
      if (periodic<M>(k)) g = minV(g, 2.0 * M_PI - (maxV(bhi, splat(hi[k])) - minV(blo, splat(lo[k]))));
      sum += g * g;
    }
    store(out + b, load<V>(A.min_cost + b) + sqrtV(sum));
  }
}

// The table of M's kernels: those of D = 2 (n + 1) at [n].
template <class M, int... n>
constexpr MetricKernels<M> kernelTable(std::integer_sequence<int, n...>) {
  return {{DimKernels{relax<M, 2 * (n + 1)>, bounds<M, 2 * (n + 1)>, mayImprove<M, 2 * (n + 1)>,
                      allPairs<M, 2 * (n + 1)>}...}};
}

}  // namespace

namespace ROADMAP_TILE_ISA {
template <class M>
const MetricKernels<M>& kernels() {
  static constexpr MetricKernels<M> table = kernelTable<M>(std::make_integer_sequence<int, kMaxSections>{});
  return table;
}
}  // namespace ROADMAP_TILE_ISA

}  // namespace roadmap::tile
