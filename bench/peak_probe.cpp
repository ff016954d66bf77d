// roadmap-peak-probe: the per-core throughput of the AVX-512 double operations the all-pairs
// kernel uses (add/sub, mul, min, and, sqrt), in instructions per ns of thread CPU time, for
// the roofline of docs/speed.md. Independent chains, so that throughput (not latency) binds.
// Not part of the product; needs an AVX-512 CPU.
#include <immintrin.h>
#include <time.h>

#include <cstdio>

#include "summary.h"

namespace {

double cpuSeconds() { return roadmap::bench::threadCpuSeconds(); }

constexpr int kChains = 12;
constexpr long kIterations = 20'000'000;

// Twelve named chains (an array would live in memory and bind on store forwarding).
template <class Op>
double instructionsPerNs(Op op) {
  __m512d x0 = _mm512_set1_pd(1.0), x1 = x0, x2 = x0, x3 = x0, x4 = x0, x5 = x0, x6 = x0, x7 = x0, x8 = x0, x9 = x0,
          x10 = x0, x11 = x0;
  const double t0 = cpuSeconds();
  for (long n = 0; n < kIterations; ++n) {
#define STEP(x) \
  x = op(x);    \
  __asm__ volatile("" : "+v"(x))
    STEP(x0);
    STEP(x1);
    STEP(x2);
    STEP(x3);
    STEP(x4);
    STEP(x5);
    STEP(x6);
    STEP(x7);
    STEP(x8);
    STEP(x9);
    STEP(x10);
    STEP(x11);
#undef STEP
  }
  const double s = cpuSeconds() - t0;
  const __m512d sum = x0 + x1 + x2 + x3 + x4 + x5 + x6 + x7 + x8 + x9 + x10 + x11;
  if (_mm512_reduce_add_pd(sum) == 42.0) std::puts("");
  return kIterations * kChains / (s * 1e9);
}

// One dependent chain of integer adds, one cycle each: cycles per ns, the clock.
double clockGHz() {
  long x = 0;
  const double t0 = cpuSeconds();
  for (long n = 0; n < kIterations * 10; ++n)
    __asm__ volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0" : "+r"(x));
  return 4.0 * kIterations * 10 / ((cpuSeconds() - t0) * 1e9);
}

}  // namespace

int main() {
  std::printf("clock_GHz %.3f\n", clockGHz());
  const __m512d c = _mm512_set1_pd(1e-9), one = _mm512_set1_pd(1.0);
  const __m512i mask = _mm512_set1_epi64(0x7fffffffffffffff);
  std::printf("op instructions_per_ns doubles_per_ns\n");
  auto report = [](const char* name, double r) { std::printf("%s %.3f %.2f\n", name, r, 8 * r); };
  report("vaddpd", instructionsPerNs([&](__m512d x) { return _mm512_add_pd(x, c); }));
  report("vmulpd", instructionsPerNs([&](__m512d x) { return _mm512_mul_pd(x, one); }));
  report("vminpd", instructionsPerNs([&](__m512d x) { return _mm512_min_pd(x, one); }));
  report("vpandq", instructionsPerNs(
                       [&](__m512d x) { return _mm512_castsi512_pd(_mm512_and_si512(_mm512_castpd_si512(x), mask)); }));
  report("vsqrtpd", instructionsPerNs([&](__m512d x) { return _mm512_sqrt_pd(x); }));
  return 0;
}
