// Experiment (2026-12-24, docs/performance.md, "grad_h's extra cost ..."): what a density chunk's
// square root and division cost on this machine. Eight independent chains of each AVX2
// instruction give its throughput (ns per 4-double or 8-float vector). One chain gives its
// latency. Compare with a density chunk (four pairs, one vsqrtpd for r and one vdivpd for
// 1/H_ab): 5.1 ns a pair within H, about 14 ns a chunk, in the paper's run on 1 thread.
// Not part of the build:
//   g++ -O2 -march=x86-64-v3 bench/experiments/divider_throughput.cpp -o /tmp/divider \
//     && /tmp/divider
#include <immintrin.h>

#include <chrono>
#include <cstdio>

namespace {

using Clock = std::chrono::steady_clock;
constexpr long kOps = 100000000;

/// ns per operation of `step` over `Chains` independent chains (unrolled: in registers).
template <int Chains, class Start, class Step>
double ns_per_op(Start start, Step step) {
  decltype(start(0)) a[Chains];
  for (int i = 0; i < Chains; ++i) a[i] = start(i);
  const auto t0 = Clock::now();
  for (long k = 0; k < kOps / Chains; ++k)
#pragma GCC unroll 8
    for (int i = 0; i < Chains; ++i) {
      a[i] = step(a[i]);
      asm volatile("" : "+x"(a[i]));  // keeps each step: nothing is hoisted or merged
    }
  const double ns = std::chrono::duration<double>(Clock::now() - t0).count() * 1e9 / kOps;
  static volatile double sink;
  sink = reinterpret_cast<const double*>(&a[0])[0];
  return ns;
}

}  // namespace

int main() {
  auto pd = [](int i) { return _mm256_set1_pd(1.5 + 1e-3 * i); };
  auto ps = [](int i) { return _mm256_set1_ps(1.5f + 1e-3f * static_cast<float>(i)); };
  const __m256d d_one = _mm256_set1_pd(1.0), d_div = _mm256_set1_pd(1.0000001);
  const __m256 s_one = _mm256_set1_ps(1.0f), s_div = _mm256_set1_ps(1.0000001f);
  auto add_pd = [&](__m256d x) { return _mm256_add_pd(x, d_one); };
  auto div_pd = [&](__m256d x) { return _mm256_div_pd(x, d_div); };
  auto sqrt_pd = [&](__m256d x) { return _mm256_sqrt_pd(_mm256_add_pd(x, d_one)); };
  auto div_ps = [&](__m256 x) { return _mm256_div_ps(x, s_div); };
  auto sqrt_ps = [&](__m256 x) { return _mm256_sqrt_ps(_mm256_add_ps(x, s_one)); };
  for (int rep = 0; rep < 2; ++rep) {
    const double add = ns_per_op<8>(pd, add_pd);
    std::printf("throughput, ns a vector: vaddpd %.2f, vdivpd %.2f, "
                "vsqrtpd %.2f (less one vaddpd), vdivps %.2f, vsqrtps %.2f (less one vaddps)\n",
                add, ns_per_op<8>(pd, div_pd), ns_per_op<8>(pd, sqrt_pd) - add,
                ns_per_op<8>(ps, div_ps), ns_per_op<8>(ps, sqrt_ps) - add);
    std::printf("latency, ns: vaddpd %.2f, vdivpd %.2f, vsqrtpd %.2f (less one vaddpd)\n",
                ns_per_op<1>(pd, add_pd), ns_per_op<1>(pd, div_pd),
                ns_per_op<1>(pd, sqrt_pd) - ns_per_op<1>(pd, add_pd));
  }
}
