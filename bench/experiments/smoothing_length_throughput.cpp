// Experiment (2026-12-25, docs/performance.md, "The smoothing lengths by vector exp and log"):
// what ADKE's per-step transcendental functions cost for the paper's 900 particles on this
// machine. Each step takes log rho_hat_a for the geometric mean g and h_a = k h0 (rho_hat_a/g)^s.
// Compared: std::log then std::pow (the engine before), std::log then std::exp of
// s (log rho_hat - log g), and glibc's libmvec four lanes at a time (the engine now). Prints the
// best of 2000 repetitions in us for the 900 particles, and how far libmvec's h lies from std's.
// Not part of the build:
//   g++ -O3 -march=x86-64-v3 bench/experiments/smoothing_length_throughput.cpp
//       -o /tmp/smoothing_lengths -lmvec && /tmp/smoothing_lengths   (one line)
#include <immintrin.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

extern "C" __m256d _ZGVdN4v_exp(__m256d);
extern "C" __m256d _ZGVdN4v_log(__m256d);

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kParticles = 900;
constexpr double kS = -0.6, kScale = 0.9 * 2.25, kLogG = 0.26;

double us(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::micro>(to - from).count();
}

}  // namespace

int main() {
  std::vector<double> rho(kParticles), logs(kParticles), h(kParticles), h_vector(kParticles);
  for (int i = 0; i < kParticles; ++i) rho[i] = 1.0 + 0.8 * std::sin(i * 0.37);
  const double g = std::exp(kLogG);
  double pow_us = 1e9, log_us = 1e9, exp_us = 1e9, vlog_us = 1e9, vexp_us = 1e9;
  volatile double sink = 0.0;
  for (int rep = 0; rep < 2000; ++rep) {
    const auto t0 = Clock::now();
    for (int i = 0; i < kParticles; ++i) h[i] = kScale * std::pow(rho[i] / g, kS);
    const auto t1 = Clock::now();
    sink = sink + h[rep % kParticles];
    for (int i = 0; i < kParticles; ++i) logs[i] = std::log(rho[i]);
    const auto t2 = Clock::now();
    sink = sink + logs[rep % kParticles];
    for (int i = 0; i < kParticles; ++i) h[i] = kScale * std::exp(kS * (logs[i] - kLogG));
    const auto t3 = Clock::now();
    sink = sink + h[rep % kParticles];
    for (int i = 0; i < kParticles; i += 4)
      _mm256_storeu_pd(&logs[i], _ZGVdN4v_log(_mm256_loadu_pd(&rho[i])));
    const auto t4 = Clock::now();
    sink = sink + logs[rep % kParticles];
    const __m256d s = _mm256_set1_pd(kS), log_g = _mm256_set1_pd(kLogG),
                  scale = _mm256_set1_pd(kScale);
    for (int i = 0; i < kParticles; i += 4) {
      const __m256d x = _mm256_mul_pd(s, _mm256_sub_pd(_mm256_loadu_pd(&logs[i]), log_g));
      _mm256_storeu_pd(&h_vector[i], _mm256_mul_pd(scale, _ZGVdN4v_exp(x)));
    }
    const auto t5 = Clock::now();
    sink = sink + h_vector[rep % kParticles];
    pow_us = std::min(pow_us, us(t0, t1));
    log_us = std::min(log_us, us(t1, t2));
    exp_us = std::min(exp_us, us(t2, t3));
    vlog_us = std::min(vlog_us, us(t3, t4));
    vexp_us = std::min(vexp_us, us(t4, t5));
  }
  double worst = 0.0;
  for (int i = 0; i < kParticles; ++i) {
    const double want = kScale * std::pow(rho[i] / g, kS);
    worst = std::max(worst, std::abs(h_vector[i] - want) / want);
  }
  std::printf("%d particles, us a step: std::log %.2f + std::pow %.2f = %.2f; std::exp %.2f;\n"
              "libmvec log %.2f + exp %.2f = %.2f; libmvec h against std::pow: %.1e relative\n",
              kParticles, log_us, pow_us, log_us + pow_us, exp_us, vlog_us, vexp_us,
              vlog_us + vexp_us, worst);
}
