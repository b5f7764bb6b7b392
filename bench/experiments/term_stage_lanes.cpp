// Experiment (2026-12-23, docs/performance.md): does the density pass's cohesive term stage
// gain from running its arithmetic in SIMD lanes (an `omp simd` loop that stores b's
// contributions in columns, then a scalar scatter), against the scalar loop the engine runs
// (a's sums in registers, b's read-modify-written per pair)? Synthetic: 900 first particles,
// 40 pairs each in range out of 44 listed, the 2-D cohesive density, force and work.
// Not part of the build: g++ -std=c++17 -O3 -march=x86-64-v3 -fno-math-errno -fopenmp
//   bench/experiments/term_stage_lanes.cpp -o /tmp/lanes && /tmp/lanes
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>
constexpr int D = 2;
struct S { std::uint32_t a, b; double dx[D]; double w, F; };
struct O { double rho_bar, acc[D], dUdt; };
struct Terms {
  double a; const double* m; const double* v;
  inline void operator()(const S& s, O& oa, O& ob) const {
    oa.rho_bar += m[s.b] * s.w; ob.rho_bar += m[s.a] * s.w;
    const double force_a = 2.0 * a * m[s.b] * s.F, force_b = 2.0 * a * m[s.a] * s.F;
    const double work_a = a * m[s.b] * s.F, work_b = a * m[s.a] * s.F;
    const double v_dx = (v[s.b * D] - v[s.a * D]) * s.dx[0] + (v[s.b * D + 1] - v[s.a * D + 1]) * s.dx[1];
    oa.dUdt += work_a * v_dx; ob.dUdt += work_b * v_dx;
    oa.acc[0] += force_a * s.dx[0]; ob.acc[0] -= force_b * s.dx[0];
    oa.acc[1] += force_a * s.dx[1]; ob.acc[1] -= force_b * s.dx[1];
  }
};
__attribute__((noinline)) void scalar(std::size_t n, const std::uint32_t* ks, const std::uint32_t* nb, const double* dx, std::size_t cap,
  const double* ws, const double* Fs, std::uint32_t a, O* out, const Terms& t) {
  O oa{};
  S s; s.a = a;
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t k = ks[j]; s.b = nb[k]; s.dx[0] = dx[k]; s.dx[1] = dx[cap + k]; s.w = ws[k]; s.F = Fs[k];
    t(s, oa, out[s.b]);
  }
  out[a].rho_bar += oa.rho_bar; out[a].acc[0] += oa.acc[0]; out[a].acc[1] += oa.acc[1]; out[a].dUdt += oa.dUdt;
}
__attribute__((noinline)) void lanes(std::size_t n, const std::uint32_t* __restrict ks, const std::uint32_t* __restrict nb, const double* __restrict dx, std::size_t cap,
  const double* __restrict ws, const double* __restrict Fs, std::uint32_t a, O* out, const Terms& t, double* __restrict col, std::uint32_t* __restrict bs) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
#pragma omp simd reduction(+ : s0, s1, s2, s3)
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t k = ks[j];
    S s; s.a = a; s.b = nb[k]; s.dx[0] = dx[k]; s.dx[1] = dx[cap + k]; s.w = ws[k]; s.F = Fs[k];
    O ca{}, cb{};
    t(s, ca, cb);
    s0 += ca.rho_bar; s1 += ca.acc[0]; s2 += ca.acc[1]; s3 += ca.dUdt;
    col[j] = cb.rho_bar; col[cap + j] = cb.acc[0]; col[2 * cap + j] = cb.acc[1]; col[3 * cap + j] = cb.dUdt;
    bs[j] = s.b;
  }
  for (std::size_t j = 0; j < n; ++j) {
    O& ob = out[bs[j]];
    ob.rho_bar += col[j]; ob.acc[0] += col[cap + j]; ob.acc[1] += col[2 * cap + j]; ob.dUdt += col[3 * cap + j];
  }
  out[a].rho_bar += s0; out[a].acc[0] += s1; out[a].acc[1] += s2; out[a].dUdt += s3;
}
int main() {
  const std::size_t N = 900, L = 44, cap = 64;
  std::mt19937 g(1);
  std::vector<double> m(N, 1.0), v(N * D);
  for (auto& x : v) x = std::uniform_real_distribution<>(-1, 1)(g);
  std::vector<std::uint32_t> nb(N * L), ks(N * L); std::vector<double> dx(N * 2 * cap), ws(N * cap), Fs(N * cap);
  for (std::size_t a = 0; a < N; ++a) for (std::size_t k = 0; k < L; ++k) {
    nb[a * L + k] = (a + 1 + k * 3) % N; ks[a * L + k] = k < 40 ? k : 0;
    dx[a * 2 * cap + k] = 0.3; dx[a * 2 * cap + cap + k] = -0.2; ws[a * cap + k] = 0.01 * k; Fs[a * cap + k] = -0.02;
  }
  Terms t{2.0, m.data(), v.data()};
  std::vector<O> out(N); std::vector<double> col(4 * cap); std::vector<std::uint32_t> bs(cap);
  for (int mode = 0; mode < 2; ++mode) for (int rep = 0; rep < 2; ++rep) {
    std::fill(out.begin(), out.end(), O{});
    auto t0 = std::chrono::steady_clock::now();
    for (int it = 0; it < 20000; ++it)
      for (std::uint32_t a = 0; a < N; ++a) {
        if (mode == 0) scalar(40, &ks[a * L], &nb[a * L], &dx[a * 2 * cap], cap, &ws[a * cap], &Fs[a * cap], a, out.data(), t);
        else lanes(40, &ks[a * L], &nb[a * L], &dx[a * 2 * cap], cap, &ws[a * cap], &Fs[a * cap], a, out.data(), t, col.data(), bs.data());
      }
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("%s %.3f s  (%.2f ns/pair) check %.6g\n", mode ? "lanes " : "scalar", s, s / (20000.0 * N * 40) * 1e9, out[5].acc[0]);
  }
}
