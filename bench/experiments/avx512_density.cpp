// Experiment (2026-12-25, thirteenth session, docs/performance.md, "Eight doubles a vector"):
// how much faster is the default density pass with 8 doubles a vector (AVX-512) instead of
// 4 (AVX2), on a machine whose AVX-512 units are full width (this session's Zen 5: vdivpd and
// vsqrtpd cost the same a zmm vector as a ymm one)? Measured against the engine's own pass
// (core/lane_pair_pass.h, lane_neighbor_pass, recording the pairs within h_ab as the run does),
// compiled in the same translation unit for x86-64-v4, on the particles of the paper's run after
// 2000 steps (a formed drop), 1 thread, in interleaved bursts (the median of the time ratios in
// the same round). The default 2-D model: rho (h_ab), rho_bar, the cohesive force and work
// (H_ab = 2 h_ab).
//
// The pass walks the engine's neighbour lists cut into chunks of up to eight consecutive
// indices, each one zmm vector of each per-particle array (positions, velocities, h and m copied
// into separate double arrays, padded by 8). All arithmetic is in double, in the engine's order
// per pair. a's sums are kept by b mod 8 (rotated, as the engine keeps them by b mod 4, so that
// they do not depend on where the runs were cut) or not rotated; b's sums are added by field, one
// zmm read-add-write each. The pairs within h_ab are recorded as (a, b, F), as by the engine.
// Not part of the build (run from the repository root after building core):
//   g++ -std=c++17 -O3 -march=x86-64-v4 -fno-math-errno -fopenmp -I. -I/usr/include/eigen3
//     bench/experiments/avx512_density.cpp build/core/libsphdrop_core.a -o /tmp/avx512_density
//     && taskset -c 0 /tmp/avx512_density [WARM_STEPS=2000] [ROUNDS=60]
#include "core/config/run_config.h"
#include "core/kernels/lucy.h"
#include "core/lane_pair_pass.h"
#include "core/physics/cohesion.h"
#include "core/physics/summation_density.h"
#include "core/scenarios.h"
#include "core/simulation.h"

#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <vector>

#if !defined(__AVX512F__)
#error "build with -march=x86-64-v4 (AVX-512)"
#endif

using namespace sphdrop;
using Clock = std::chrono::steady_clock;
constexpr int D = 2;
using Kernel = LucyKernel<D>;

struct Sums {
  std::vector<double> rho, rho_bar, ax, ay, dU;
  explicit Sums(std::size_t n) : rho(n), rho_bar(n), ax(n), ay(n), dU(n) {}
};

/// Per-particle data as separate double arrays, padded by 8 so that a chunk's load stays inside.
struct WideState {
  std::vector<double> x, y, vx, vy, h, m;
  explicit WideState(const Particles<D>& p) {
    const std::size_t n = p.size(), padded = n + 8;
    for (auto* f : {&x, &y, &vx, &vy, &h, &m}) f->assign(padded, 0.0);
    for (std::size_t a = 0; a < n; ++a) {
      x[a] = p.x[a][0];
      y[a] = p.x[a][1];
      vx[a] = p.v[a][0];
      vy[a] = p.v[a][1];
      h[a] = p.h[a];
      m[a] = p.m[a];
    }
    for (std::size_t a = n; a < padded; ++a) h[a] = 1.0;  // no division by zero past n
  }
};

/// Lucy's W and F (core/kernels/lucy.h, value_and_factor_inv) for eight pairs at 1/h = inv_h,
/// zero outside `within`.
struct Lucy8 {
  __m512d w, F;
};
inline Lucy8 lucy8(__m512d r, __m512d inv_h, __mmask8 within) {
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d q = _mm512_mul_pd(r, inv_h), s = _mm512_sub_pd(one, q), s2 = _mm512_mul_pd(s, s);
  const __m512d c = _mm512_mul_pd(_mm512_set1_pd(Kernel::norm), _mm512_mul_pd(inv_h, inv_h));
  const __m512d w = _mm512_mul_pd(_mm512_mul_pd(c, _mm512_fmadd_pd(_mm512_set1_pd(3.0), q, one)),
                                  _mm512_mul_pd(s2, s));
  const __m512d F = _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(-12.0), c),
                                  _mm512_mul_pd(_mm512_mul_pd(inv_h, inv_h), s2));
  return {_mm512_maskz_mov_pd(within, w), _mm512_maskz_mov_pd(within, F)};
}

/// x with lane i moved to lane (i + k) mod 8.
inline __m512d rotated8(__m512d x, unsigned k) {
  const __m512i index = _mm512_and_si512(
      _mm512_sub_epi64(_mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7), _mm512_set1_epi64(k)),
      _mm512_set1_epi64(7));
  return _mm512_permutexvar_pd(index, x);
}

inline void add_b(double* at, __m512d v) {
  _mm512_storeu_pd(at, _mm512_add_pd(_mm512_loadu_pd(at), v));
}

/// Chunk lengths: lane i of the chunk at j is in when nb[j + i] = nb[j] + i.
template <class Chunk>
inline void for_each_chunk8(const std::uint32_t* nb, std::size_t count, Chunk&& chunk) {
  for (std::size_t j = 0, lanes = 0; j < count; j += lanes) {
    const std::uint32_t b0 = nb[j];
    lanes = 1;
    while (lanes < 8 && j + lanes < count && nb[j + lanes] == b0 + lanes) ++lanes;
    chunk(b0, static_cast<int>(lanes));
  }
}

template <bool rotate>
void wide_pass(const NeighborList<D>& list, const WideState& f, double attraction, Sums& out,
               std::vector<ListedPair>& shorts, std::vector<std::uint32_t>& buffer) {
  const std::size_t n = f.x.size() - 8;
  static thread_local std::vector<double> sb;
  sb.assign(5 * (n + 8), 0.0);
  double* const s_rho = sb.data();
  double* const s_rho_bar = s_rho + (n + 8);
  double* const s_ax = s_rho_bar + (n + 8);
  double* const s_ay = s_ax + (n + 8);
  double* const s_dU = s_ay + (n + 8);
  shorts.resize(list.pair_count() + 8);
  ListedPair* const recorded = shorts.data();
  std::size_t n_h = 0;
  const __m512d one = _mm512_set1_pd(1.0), half = _mm512_set1_pd(0.5), two = _mm512_set1_pd(2.0);
  const __m512d att = _mm512_set1_pd(attraction), zero = _mm512_setzero_pd();
  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t count = list.count(a);
    if (buffer.size() < count) buffer.resize(count);
    const std::uint32_t* nb = list.neighbors(a, buffer.data());
    const __m512d xa = _mm512_set1_pd(f.x[a]), ya = _mm512_set1_pd(f.y[a]),
                  vxa = _mm512_set1_pd(f.vx[a]), vya = _mm512_set1_pd(f.vy[a]),
                  ha = _mm512_set1_pd(f.h[a]), ma = _mm512_set1_pd(f.m[a]);
    __m512d a_rho = zero, a_rho_bar = zero, a_ax = zero, a_ay = zero, a_dU = zero;
    auto chunk = [&](std::uint32_t b0, int lanes) __attribute__((always_inline)) {
      const __mmask8 in_lanes = static_cast<__mmask8>((1u << lanes) - 1);
      const __m512d xb = _mm512_loadu_pd(&f.x[b0]), yb = _mm512_loadu_pd(&f.y[b0]);
      const __m512d hb = _mm512_loadu_pd(&f.h[b0]), mb = _mm512_loadu_pd(&f.m[b0]);
      const __m512d dx = _mm512_sub_pd(xa, xb), dy = _mm512_sub_pd(ya, yb);
      const __m512d r2 = _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx));
      const __m512d hab = _mm512_mul_pd(half, _mm512_add_pd(ha, hb));
      const __m512d Hab = _mm512_mul_pd(two, hab);
      const __mmask8 in_H =
          _mm512_mask_cmp_pd_mask(in_lanes, r2, _mm512_mul_pd(Hab, Hab), _CMP_LT_OQ);
      if (!in_H) return;
      const __m512d r = _mm512_sqrt_pd(r2);
      const __m512d inv_H = _mm512_div_pd(one, Hab);
      const Lucy8 kH = lucy8(r, inv_H, in_H);
      const __m512d v_dx =
          _mm512_fmadd_pd(_mm512_sub_pd(_mm512_loadu_pd(&f.vy[b0]), vya), dy,
                          _mm512_mul_pd(_mm512_sub_pd(_mm512_loadu_pd(&f.vx[b0]), vxa), dx));
      auto into_a = [&](__m512d v) { return rotate ? rotated8(v, b0 & 7) : v; };
      a_rho_bar = _mm512_add_pd(a_rho_bar, into_a(_mm512_mul_pd(mb, kH.w)));
      add_b(s_rho_bar + b0, _mm512_mul_pd(ma, kH.w));
      const __m512d aF = _mm512_mul_pd(att, kH.F);
      const __m512d fa = _mm512_mul_pd(mb, aF), fb = _mm512_mul_pd(ma, aF);
      const __m512d fa2 = _mm512_add_pd(fa, fa), fb2 = _mm512_add_pd(fb, fb);
      a_ax = _mm512_add_pd(a_ax, into_a(_mm512_mul_pd(fa2, dx)));
      a_ay = _mm512_add_pd(a_ay, into_a(_mm512_mul_pd(fa2, dy)));
      a_dU = _mm512_add_pd(a_dU, into_a(_mm512_mul_pd(fa, v_dx)));
      add_b(s_ax + b0, _mm512_mul_pd(fb2, _mm512_sub_pd(zero, dx)));
      add_b(s_ay + b0, _mm512_mul_pd(fb2, _mm512_sub_pd(zero, dy)));
      add_b(s_dU + b0, _mm512_mul_pd(fb, v_dx));
      const __mmask8 in_h = _mm512_mask_cmp_pd_mask(in_H, r, hab, _CMP_LT_OQ);
      if (in_h) {  // the kernel at h_ab = H_ab / 2: 1/h = 2/H
        const Lucy8 kh = lucy8(r, _mm512_mul_pd(two, inv_H), in_h);
        a_rho = _mm512_add_pd(a_rho, into_a(_mm512_mul_pd(mb, kh.w)));
        add_b(s_rho + b0, _mm512_mul_pd(ma, kh.w));
        alignas(64) double Fl[8];
        _mm512_store_pd(Fl, kh.F);
        for (int i = 0; i < 8; ++i) {  // each lane written, the next one over it if not in h
          recorded[n_h] = {std::uint32_t(a), b0 + i, Fl[i]};
          n_h += in_h >> i & 1;
        }
      }
    };
    for_each_chunk8(nb, count, chunk);
    s_rho[a] += _mm512_reduce_add_pd(a_rho);
    s_rho_bar[a] += _mm512_reduce_add_pd(a_rho_bar);
    s_ax[a] += _mm512_reduce_add_pd(a_ax);
    s_ay[a] += _mm512_reduce_add_pd(a_ay);
    s_dU[a] += _mm512_reduce_add_pd(a_dU);
  }
  shorts.resize(n_h);
  for (std::size_t a = 0; a < n; ++a) {
    out.rho[a] = s_rho[a];
    out.rho_bar[a] = s_rho_bar[a];
    out.ax[a] = s_ax[a];
    out.ay[a] = s_ay[a];
    out.dU[a] = s_dU[a];
  }
}

/// The same with 4 doubles a vector (AVX2 width, AVX-512VL masks), chunks of up to four: what
/// this hand-written pass gains from the width alone.
struct Lucy4 {
  __m256d w, F;
};
inline Lucy4 lucy4(__m256d r, __m256d inv_h, __mmask8 within) {
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d q = _mm256_mul_pd(r, inv_h), s = _mm256_sub_pd(one, q), s2 = _mm256_mul_pd(s, s);
  const __m256d c = _mm256_mul_pd(_mm256_set1_pd(Kernel::norm), _mm256_mul_pd(inv_h, inv_h));
  const __m256d w = _mm256_mul_pd(_mm256_mul_pd(c, _mm256_fmadd_pd(_mm256_set1_pd(3.0), q, one)),
                                  _mm256_mul_pd(s2, s));
  const __m256d F = _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(-12.0), c),
                                  _mm256_mul_pd(_mm256_mul_pd(inv_h, inv_h), s2));
  return {_mm256_maskz_mov_pd(within, w), _mm256_maskz_mov_pd(within, F)};
}
inline __m256d rotated4(__m256d x, unsigned k) {
  const __m256i index = _mm256_and_si256(
      _mm256_sub_epi64(_mm256_setr_epi64x(0, 1, 2, 3), _mm256_set1_epi64x(k)),
      _mm256_set1_epi64x(3));
  return _mm256_permutexvar_pd(index, x);
}
inline void add_b(double* at, __m256d v) {
  _mm256_storeu_pd(at, _mm256_add_pd(_mm256_loadu_pd(at), v));
}
inline double reduce_add4(__m256d v) {
  alignas(32) double t[4];
  _mm256_store_pd(t, v);
  return (t[0] + t[1]) + (t[2] + t[3]);
}
template <class Chunk>
inline void for_each_chunk4(const std::uint32_t* nb, std::size_t count, Chunk&& chunk) {
  for (std::size_t j = 0, lanes = 0; j < count; j += lanes) {
    const std::uint32_t b0 = nb[j];
    lanes = 1;
    while (lanes < 4 && j + lanes < count && nb[j + lanes] == b0 + lanes) ++lanes;
    chunk(b0, static_cast<int>(lanes));
  }
}

template <bool rotate, bool skip_empty = true, int aos = 0>  // aos: 1 x, 2 v, 3 both interleaved
void narrow_pass(const NeighborList<D>& list, const WideState& f, double attraction, Sums& out,
               std::vector<ListedPair>& shorts, std::vector<std::uint32_t>& buffer,
               const Particles<D>* p = nullptr) {
  const double* const aos_x = p ? reinterpret_cast<const double*>(p->x.data()) : nullptr;
  const double* const aos_v = p ? reinterpret_cast<const double*>(p->v.data()) : nullptr;
  const double* const aos_h = p ? p->h.data() : nullptr;
  const double* const aos_m = p ? p->m.data() : nullptr;
  const std::size_t n = f.x.size() - 8;
  static thread_local std::vector<double> sb;
  sb.assign(5 * (n + 8), 0.0);
  double* const s_rho = sb.data();
  double* const s_rho_bar = s_rho + (n + 8);
  double* const s_ax = s_rho_bar + (n + 8);
  double* const s_ay = s_ax + (n + 8);
  double* const s_dU = s_ay + (n + 8);
  shorts.resize(list.pair_count() + 8);
  ListedPair* const recorded = shorts.data();
  std::size_t n_h = 0;
  const __m256d one = _mm256_set1_pd(1.0), half = _mm256_set1_pd(0.5), two = _mm256_set1_pd(2.0);
  const __m256d att = _mm256_set1_pd(attraction), zero = _mm256_setzero_pd();
  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t count = list.count(a);
    if (buffer.size() < count) buffer.resize(count);
    const std::uint32_t* nb = list.neighbors(a, buffer.data());
    const __m256d xa = _mm256_set1_pd(f.x[a]), ya = _mm256_set1_pd(f.y[a]),
                  vxa = _mm256_set1_pd(f.vx[a]), vya = _mm256_set1_pd(f.vy[a]),
                  ha = _mm256_set1_pd(f.h[a]), ma = _mm256_set1_pd(f.m[a]);
    __m256d a_rho = zero, a_rho_bar = zero, a_ax = zero, a_ay = zero, a_dU = zero;
    auto chunk = [&](std::uint32_t b0, int lanes) __attribute__((always_inline)) {
      const __mmask8 in_lanes = static_cast<__mmask8>((1u << lanes) - 1);
      __m256d xb, yb, hb, mb, vxb, vyb;
      // as the engine loads them: interleaved (x0 y0 x1 y1 ...), the bounds checked
      xb = _mm256_loadu_pd(&f.x[b0]);
      yb = _mm256_loadu_pd(&f.y[b0]);
      hb = _mm256_loadu_pd(&f.h[b0]);
      mb = _mm256_loadu_pd(&f.m[b0]);
      vxb = _mm256_loadu_pd(&f.vx[b0]);
      vyb = _mm256_loadu_pd(&f.vy[b0]);
      if constexpr (aos & 1) {
        Lanes xl[2];
        detail::load_lanes<D>(aos_x, b0, n, xl);
        xb = reinterpret_cast<__m256d>(xl[0].v);
        yb = reinterpret_cast<__m256d>(xl[1].v);
        hb = reinterpret_cast<__m256d>(detail::load_lanes(aos_h, b0, n).v);
        mb = reinterpret_cast<__m256d>(detail::load_lanes(aos_m, b0, n).v);
      }
      if constexpr (aos & 2) {
        Lanes vl[2];
        detail::load_lanes<D>(aos_v, b0, n, vl);
        vxb = reinterpret_cast<__m256d>(vl[0].v);
        vyb = reinterpret_cast<__m256d>(vl[1].v);
      }
      const __m256d dx = _mm256_sub_pd(xa, xb), dy = _mm256_sub_pd(ya, yb);
      const __m256d r2 = _mm256_fmadd_pd(dy, dy, _mm256_mul_pd(dx, dx));
      const __m256d hab = _mm256_mul_pd(half, _mm256_add_pd(ha, hb));
      const __m256d Hab = _mm256_mul_pd(two, hab);
      const __mmask8 in_H =
          _mm256_mask_cmp_pd_mask(in_lanes, r2, _mm256_mul_pd(Hab, Hab), _CMP_LT_OQ);
      if (skip_empty && !in_H) return;
      const __m256d r = _mm256_sqrt_pd(r2);
      const __m256d inv_H = _mm256_div_pd(one, Hab);
      const Lucy4 kH = lucy4(r, inv_H, in_H);
      const __m256d v_dx =
          _mm256_fmadd_pd(_mm256_sub_pd(vyb, vya), dy, _mm256_mul_pd(_mm256_sub_pd(vxb, vxa), dx));
      auto into_a = [&](__m256d v) { return rotate ? rotated4(v, b0 & 3) : v; };
      a_rho_bar = _mm256_add_pd(a_rho_bar, into_a(_mm256_mul_pd(mb, kH.w)));
      add_b(s_rho_bar + b0, _mm256_mul_pd(ma, kH.w));
      const __m256d aF = _mm256_mul_pd(att, kH.F);
      const __m256d fa = _mm256_mul_pd(mb, aF), fb = _mm256_mul_pd(ma, aF);
      const __m256d fa2 = _mm256_add_pd(fa, fa), fb2 = _mm256_add_pd(fb, fb);
      a_ax = _mm256_add_pd(a_ax, into_a(_mm256_mul_pd(fa2, dx)));
      a_ay = _mm256_add_pd(a_ay, into_a(_mm256_mul_pd(fa2, dy)));
      a_dU = _mm256_add_pd(a_dU, into_a(_mm256_mul_pd(fa, v_dx)));
      add_b(s_ax + b0, _mm256_mul_pd(fb2, _mm256_sub_pd(zero, dx)));
      add_b(s_ay + b0, _mm256_mul_pd(fb2, _mm256_sub_pd(zero, dy)));
      add_b(s_dU + b0, _mm256_mul_pd(fb, v_dx));
      const __mmask8 in_h = _mm256_mask_cmp_pd_mask(in_H, r, hab, _CMP_LT_OQ);
      if (in_h) {  // the kernel at h_ab = H_ab / 2: 1/h = 2/H
        const Lucy4 kh = lucy4(r, _mm256_mul_pd(two, inv_H), in_h);
        a_rho = _mm256_add_pd(a_rho, into_a(_mm256_mul_pd(mb, kh.w)));
        add_b(s_rho + b0, _mm256_mul_pd(ma, kh.w));
        alignas(32) double Fl[4];
        _mm256_store_pd(Fl, kh.F);
        for (int i = 0; i < 4; ++i) {  // each lane written, the next one over it if not in h
          recorded[n_h] = {std::uint32_t(a), b0 + i, Fl[i]};
          n_h += in_h >> i & 1;
        }
      }
    };
    for_each_chunk4(nb, count, chunk);
    s_rho[a] += reduce_add4(a_rho);
    s_rho_bar[a] += reduce_add4(a_rho_bar);
    s_ax[a] += reduce_add4(a_ax);
    s_ay[a] += reduce_add4(a_ay);
    s_dU[a] += reduce_add4(a_dU);
  }
  shorts.resize(n_h);
  for (std::size_t a = 0; a < n; ++a) {
    out.rho[a] = s_rho[a];
    out.rho_bar[a] = s_rho_bar[a];
    out.ax[a] = s_ax[a];
    out.ay[a] = s_ay[a];
    out.dU[a] = s_dU[a];
  }
}

int main(int argc, char** argv) {
  const int warm_steps = argc > 1 ? std::atoi(argv[1]) : 2000;
  std::ifstream in("examples/fig1-adke-d3.json");
  const RunConfig cfg = RunConfig::from_json(config::json::parse(in));
  omp_set_num_threads(1);
  Simulation<D> sim(cfg.physics, make_lattice<D>(cfg.initial));
  sim.set_uniform_temperature(cfg.initial.temperature);
  for (int s = 0; s < warm_steps; ++s) sim.step();
  const Particles<D>& p = sim.particles();
  const std::size_t n = p.size();
  const PhysicsParams& params = cfg.physics;
  const CohesiveRange range_H = params.cohesive_range();
  const double attraction = std::get<VanDerWaals>(params.eos).attraction();

  NeighborList<D> list;
  list.build(p.x, p.h, params.h0, range_H.c, params.neighbor_skin, params.h0);
  PairAccumulator acc;
  PairLists short_pairs;
  const SummationDensity<D> density{p.m.data()};
  const CohesiveDensity<D> cohesive_density{p.m.data()};
  const CohesiveForce<D> cohesion{attraction, p.v.data()};
  const PairGeometry<D> geometry{p.x, p.h, params.h0, range_H, p.m};
  using Out = PassOutputs<SmoothedDensitySum, CohesiveDensitySum, Rates<D>>;
  Sums engine(n), wide(n);
  auto engine_pass = [&] {
    return lane_neighbor_pass<Kernel, Out>(
        acc, list, geometry, PairRecord{&short_pairs},
        [&](std::size_t a, const auto& s) {
          engine.rho[a] = static_cast<const SmoothedDensitySum&>(s).rho;
          engine.rho_bar[a] = static_cast<const CohesiveDensitySum&>(s).rho_bar;
          const Rates<D>& r = s;
          engine.ax[a] = r.acc[0];
          engine.ay[a] = r.acc[1];
          engine.dU[a] = r.dUdt;
        },
        cohesive_density, cohesion, density);
  };
  const PassCounts counts = engine_pass();
  const WideState ws(p);
  std::vector<ListedPair> shorts;
  std::vector<std::uint32_t> buffer;

  auto compare = [&](const char* label) {
    double rho = 0, rho_bar = 0, force = 0, work = 0, force_scale = 0, work_scale = 0;
    double px = 0, py = 0;
    for (std::size_t a = 0; a < n; ++a) {
      rho = std::max(rho, std::fabs(wide.rho[a] - engine.rho[a]) / engine.rho[a]);
      rho_bar = std::max(rho_bar, std::fabs(wide.rho_bar[a] - engine.rho_bar[a]) / engine.rho_bar[a]);
      force = std::max(force, std::hypot(wide.ax[a] - engine.ax[a], wide.ay[a] - engine.ay[a]));
      force_scale = std::max(force_scale, std::hypot(engine.ax[a], engine.ay[a]));
      work = std::max(work, std::fabs(wide.dU[a] - engine.dU[a]));
      work_scale = std::max(work_scale, std::fabs(engine.dU[a]));
      px += p.m[a] * wide.ax[a];
      py += p.m[a] * wide.ay[a];
    }
    std::printf("%-18s against the engine: rho %.1e  rho_bar %.1e  force %.1e  work %.1e (of the "
                "largest)  sum m a %.1e  pairs within h %zu (engine %zu)\n",
                label, rho, rho_bar, force / force_scale, work / work_scale,
                std::hypot(px, py) / force_scale, shorts.size(), counts.pairs_recorded);
  };
  std::printf("%zu particles after %d steps, %zu listed pairs, %zu within H, %zu within h\n", n,
              warm_steps, list.pair_count(), counts.pairs_in_range, counts.pairs_recorded);
  wide_pass<true>(list, ws, attraction, wide, shorts, buffer);
  compare("8 doubles, rotated");
  wide_pass<false>(list, ws, attraction, wide, shorts, buffer);
  compare("8 doubles");
  narrow_pass<true>(list, ws, attraction, wide, shorts, buffer);
  compare("4 doubles, rotated");
  narrow_pass<true, true, 3>(list, ws, attraction, wide, shorts, buffer, &p);
  compare("4 doubles, x v AoS");

  struct Variant {
    const char* label;
    std::function<void()> run;
    std::vector<double> ratios;
  };
  std::vector<Variant> variants{
      {"8 doubles, a's by b mod 8", [&] { wide_pass<true>(list, ws, attraction, wide, shorts, buffer); }, {}},
      {"8 doubles, a's not by b", [&] { wide_pass<false>(list, ws, attraction, wide, shorts, buffer); }, {}},
      {"4 doubles, a's by b mod 4", [&] { narrow_pass<true>(list, ws, attraction, wide, shorts, buffer); }, {}},
      {"4 doubles, a's not by b", [&] { narrow_pass<false>(list, ws, attraction, wide, shorts, buffer); }, {}},
      {"4 doubles, by b mod 4, no skip", [&] { narrow_pass<true, false>(list, ws, attraction, wide, shorts, buffer); }, {}},
      {"4 doubles, by b mod 4, x v interleaved", [&] { narrow_pass<true, true, 3>(list, ws, attraction, wide, shorts, buffer, &p); }, {}},
      {"4 doubles, by b mod 4, x interleaved", [&] { narrow_pass<true, true, 1>(list, ws, attraction, wide, shorts, buffer, &p); }, {}},
      {"4 doubles, by b mod 4, v interleaved", [&] { narrow_pass<true, true, 2>(list, ws, attraction, wide, shorts, buffer, &p); }, {}},
  };
  const int rounds = argc > 2 ? std::atoi(argv[2]) : 60, reps = 100;
  auto burst = [&](const std::function<void()>& f) {
    const auto t0 = Clock::now();
    for (int i = 0; i < reps; ++i) f();
    return std::chrono::duration<double>(Clock::now() - t0).count() / reps;
  };
  std::vector<double> engine_times;
  const std::function<void()> engine_run = [&] { engine_pass(); };
  for (int round = 0; round < rounds; ++round) {
    const double e = burst(engine_run);
    engine_times.push_back(e);
    for (auto& v : variants) v.ratios.push_back(e / burst(v.run));
  }
  auto median = [](std::vector<double> x) {
    std::sort(x.begin(), x.end());
    return x[x.size() / 2];
  };
  const double e = median(engine_times);
  std::printf("engine (4 doubles a vector, built for x86-64-v4): median %.1f us a pass, %.2f ns a "
              "pair within H\n", 1e6 * e, 1e9 * e / counts.pairs_in_range);
  for (auto& v : variants) {
    std::sort(v.ratios.begin(), v.ratios.end());
    std::printf("  %-28s engine / it: median %.3f (quartiles %.3f, %.3f)\n", v.label,
                v.ratios[v.ratios.size() / 2], v.ratios[v.ratios.size() / 4],
                v.ratios[3 * v.ratios.size() / 4]);
  }
  return 0;
}
