// Experiment (2026-12-25, docs/performance.md, "Eight floats a vector"): how much faster would
// the default density pass be with its geometry and cohesive kernel eight floats a vector
// instead of four doubles? That is the one change left that halves the vector arithmetic per
// pair, which the eighth session found the pass is bound by. Measured against the engine's own
// pass (core/lane_pair_pass.h, lane_neighbor_pass, recording the pairs within h_ab as the run
// does) on the particles of the paper's run after 2000 steps (a formed drop), 1 thread, in
// interleaved bursts (the median of each variant's time ratio to the engine's in the same round).
// The default 2-D model: rho (h_ab), rho_bar, the cohesive force and work (H_ab = 2 h_ab).
//
// The float passes walk the same decoded neighbour lists, from float copies of x, v, h and m,
// cut into chunks of up to eight consecutive indices (one AVX register of floats per array, no
// gather). b's sums are added in double (two 4-double read-add-writes a field), so that the
// per-thread sums and their reduction stay in double. Variants:
//   f32 terms    - forces, work and densities multiplied out in float, a's sums in float lanes;
//   f64 terms    - x_a - x_b and the kernel in float, the masses, terms and sums in double (each
//                  pair's force then as antisymmetric as the engine's: sum m a to 1e-14);
//   a's by b mod 8 / mod 4 - a's lanes rotated as the engine's are (its sums then do not depend
//                  on where the runs were cut, that is on the pairs listed beyond the range);
//   aligned blocks - chunks of the entries in one block 8k .. 8k + 7 (no rotation needed).
// All record the pairs within h_ab (a, b, F) as the engine does.
// Not part of the build (run from the repository root after building core):
//   g++ -std=c++17 -O3 -march=x86-64-v3 -fno-math-errno -fopenmp -I. -I/usr/include/eigen3
//     bench/experiments/float_lanes_density.cpp build/core/libsphdrop_core.a -o /tmp/float_lanes
//     && taskset -c 0 /tmp/float_lanes [WARM_STEPS=2000] [ROUNDS=60]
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

using namespace sphdrop;
using Clock = std::chrono::steady_clock;
constexpr int D = 2;
using Kernel = LucyKernel<D>;
using Vec = Eigen::Matrix<double, D, 1>;

struct Sums {
  std::vector<double> rho, rho_bar, ax, ay, dU;
  explicit Sums(std::size_t n) : rho(n), rho_bar(n), ax(n), ay(n), dU(n) {}
};

/// Per-particle data as float arrays, padded by 8 so that a chunk's load never leaves them.
struct FloatState {
  std::vector<float> x, y, vx, vy, h, m;
  explicit FloatState(const Particles<D>& p) {
    const std::size_t n = p.size(), padded = n + 8;
    for (auto* f : {&x, &y, &vx, &vy, &h, &m}) f->assign(padded, 0.0f);
    for (std::size_t a = 0; a < n; ++a) {
      x[a] = float(p.x[a][0]);
      y[a] = float(p.x[a][1]);
      vx[a] = float(p.v[a][0]);
      vy[a] = float(p.v[a][1]);
      h[a] = float(p.h[a]);
      m[a] = float(p.m[a]);
    }
    for (std::size_t a = n; a < padded; ++a) h[a] = 1.0f;  // no division by zero past n
  }
};

inline double hsum(__m256 v) {
  const __m256d lo = _mm256_cvtps_pd(_mm256_castps256_ps128(v));
  const __m256d hi = _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1));
  const __m256d s = _mm256_add_pd(lo, hi);
  alignas(32) double t[4];
  _mm256_store_pd(t, s);
  return (t[0] + t[1]) + (t[2] + t[3]);
}

/// b's eight float contributions added into the double sums at b0 .. b0 + 7.
inline void add_b(double* at, __m256 v) {
  const __m256d lo = _mm256_cvtps_pd(_mm256_castps256_ps128(v));
  const __m256d hi = _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1));
  _mm256_storeu_pd(at, _mm256_add_pd(_mm256_loadu_pd(at), lo));
  _mm256_storeu_pd(at + 4, _mm256_add_pd(_mm256_loadu_pd(at + 4), hi));
}
inline void add_b(double* at, __m256d lo, __m256d hi) {
  _mm256_storeu_pd(at, _mm256_add_pd(_mm256_loadu_pd(at), lo));
  _mm256_storeu_pd(at + 4, _mm256_add_pd(_mm256_loadu_pd(at + 4), hi));
}
inline __m256d low_pd(__m256 v) { return _mm256_cvtps_pd(_mm256_castps256_ps128(v)); }
inline __m256d high_pd(__m256 v) { return _mm256_cvtps_pd(_mm256_extractf128_ps(v, 1)); }

/// x with lane i moved to lane (i + k) mod 8.
inline __m256 rotated8(__m256 x, unsigned k) {
  const __m256i index = _mm256_and_si256(
      _mm256_sub_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_epi32(int(k))),
      _mm256_set1_epi32(7));
  return _mm256_permutevar8x32_ps(x, index);
}
/// x with lane i moved to lane (i + k) mod 4 (doubles).
inline __m256d rotated4(__m256d x, unsigned k) {
  const __m256i d = _mm256_and_si256(
      _mm256_sub_epi32(_mm256_setr_epi32(0, 0, 1, 1, 2, 2, 3, 3), _mm256_set1_epi32(int(k))),
      _mm256_set1_epi32(3));
  const __m256i index = _mm256_add_epi32(_mm256_add_epi32(d, d), _mm256_setr_epi32(0, 1, 0, 1, 0, 1, 0, 1));
  return _mm256_castsi256_pd(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(x), index));
}

/// Lucy's W and F (core/kernels/lucy.h) for eight pairs at 1/h = inv_h, zero outside `within`.
struct Lucy8 {
  __m256 w, F;
};
inline Lucy8 lucy8(__m256 r, __m256 inv_h, __m256 within) {
  const __m256 one = _mm256_set1_ps(1.0f);
  const __m256 q = _mm256_mul_ps(r, inv_h), s = _mm256_sub_ps(one, q), s2 = _mm256_mul_ps(s, s);
  const __m256 c = _mm256_mul_ps(_mm256_set1_ps(float(Kernel::norm)), _mm256_mul_ps(inv_h, inv_h));
  const __m256 w = _mm256_mul_ps(_mm256_mul_ps(c, _mm256_fmadd_ps(_mm256_set1_ps(3.0f), q, one)),
                                 _mm256_mul_ps(s2, s));
  const __m256 F = _mm256_mul_ps(_mm256_mul_ps(_mm256_set1_ps(-12.0f), c),
                                 _mm256_mul_ps(_mm256_mul_ps(inv_h, inv_h), s2));
  return {_mm256_and_ps(w, within), _mm256_and_ps(F, within)};
}

/// Chunk lengths: lane i of the chunk at j is in when nb[j + i] = nb[j] + i.
template <class Chunk>
inline void for_each_chunk8(const std::uint32_t* nb, std::size_t count, Chunk&& chunk) {
  for (std::size_t j = 0, lanes = 0; j < count; j += lanes) {
    const std::uint32_t b0 = nb[j];
    lanes = 1;
    while (lanes < 8 && j + lanes < count && nb[j + lanes] == b0 + lanes) ++lanes;
    chunk(j, b0, static_cast<int>(lanes));
  }
}

/// Or: the entries in one aligned block of eight indices 8k .. 8k + 7 as one chunk (b0 = 8k,
/// lane i for b = b0 + i, `bits` the lanes listed), so that lane i always holds b mod 8 = i.
template <class Chunk>
inline void for_each_block8(const std::uint32_t* nb, std::size_t count, Chunk&& chunk) {
  for (std::size_t j = 0; j < count;) {
    const std::uint32_t block = nb[j] >> 3;
    unsigned bits = 0;
    for (; j < count && (nb[j] >> 3) == block; ++j) bits |= 1u << (nb[j] & 7);
    chunk(block << 3, bits);
  }
}

enum class Cut { runs_rotated, runs, aligned };

template <bool float_terms, bool rotate, Cut cut = rotate ? Cut::runs_rotated : Cut::runs>
void float_pass(const NeighborList<D>& list, const FloatState& f, double attraction,
                Sums& out, std::vector<ListedPair>& shorts, std::vector<std::uint32_t>& buffer) {
  const std::size_t n = f.x.size() - 8;
  for (auto* s : {&out.rho, &out.rho_bar, &out.ax, &out.ay, &out.dU})
    std::fill(s->begin(), s->end(), 0.0);
  // the double sums for b are padded too (a chunk's write never leaves them)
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
  const __m256 one = _mm256_set1_ps(1.0f), half = _mm256_set1_ps(0.5f), two = _mm256_set1_ps(2.0f);
  const __m256i lane_index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const float af = float(attraction);
  for (std::size_t a = 0; a < n; ++a) {
    const std::size_t count = list.count(a);
    if (buffer.size() < count) buffer.resize(count);
    const std::uint32_t* nb = list.neighbors(a, buffer.data());
    const __m256 xa = _mm256_set1_ps(f.x[a]), ya = _mm256_set1_ps(f.y[a]),
                 vxa = _mm256_set1_ps(f.vx[a]), vya = _mm256_set1_ps(f.vy[a]),
                 ha = _mm256_set1_ps(f.h[a]), ma = _mm256_set1_ps(f.m[a]);
    __m256 a_rho = _mm256_setzero_ps(), a_rho_bar = a_rho, a_ax = a_rho, a_ay = a_rho,
           a_dU = a_rho;
    __m256d d_ax = _mm256_setzero_pd(), d_ay = d_ax, d_dU = d_ax;  // f64 terms
    const double mad = f.m[a];
    auto chunk = [&](std::uint32_t b0, __m256 in_lanes) __attribute__((always_inline)) {
      const __m256 xb = _mm256_loadu_ps(&f.x[b0]), yb = _mm256_loadu_ps(&f.y[b0]);
      const __m256 hb = _mm256_loadu_ps(&f.h[b0]), mb = _mm256_loadu_ps(&f.m[b0]);
      const __m256 dx = _mm256_sub_ps(xa, xb), dy = _mm256_sub_ps(ya, yb);
      const __m256 r2 = _mm256_fmadd_ps(dy, dy, _mm256_mul_ps(dx, dx));
      const __m256 hab = _mm256_mul_ps(half, _mm256_add_ps(ha, hb));
      const __m256 Hab = _mm256_mul_ps(two, hab);
      const __m256 in_H =
          _mm256_and_ps(_mm256_cmp_ps(r2, _mm256_mul_ps(Hab, Hab), _CMP_LT_OQ), in_lanes);
      if (_mm256_movemask_ps(in_H) == 0) return;
      const __m256 r = _mm256_sqrt_ps(r2);
      const __m256 inv_H = _mm256_div_ps(one, Hab);
      const Lucy8 kH = lucy8(r, inv_H, in_H);
      const __m256 w = kH.w, F = kH.F;
      const __m256 v_dx =
          _mm256_fmadd_ps(_mm256_sub_ps(_mm256_loadu_ps(&f.vy[b0]), vya), dy,
                          _mm256_mul_ps(_mm256_sub_ps(_mm256_loadu_ps(&f.vx[b0]), vxa), dx));
      // a's sums by b mod 8 (f32) or b mod 4 (f64), as the engine keeps them by b mod 4, so that
      // they do not depend on where the list's runs were cut
      auto into_a = [&](__m256 v) { return rotate ? rotated8(v, b0 & 7) : v; };
      auto into_a4 = [&](__m256d v) { return rotate ? rotated4(v, b0 & 3) : v; };
      a_rho_bar = _mm256_add_ps(a_rho_bar, into_a(_mm256_mul_ps(mb, w)));
      add_b(s_rho_bar + b0, _mm256_mul_ps(ma, w));
      if constexpr (float_terms) {
        const __m256 af_F = _mm256_mul_ps(_mm256_set1_ps(af), F);
        const __m256 fa = _mm256_mul_ps(mb, af_F), fb = _mm256_mul_ps(ma, af_F);
        a_ax = _mm256_add_ps(a_ax, into_a(_mm256_mul_ps(_mm256_add_ps(fa, fa), dx)));
        a_ay = _mm256_add_ps(a_ay, into_a(_mm256_mul_ps(_mm256_add_ps(fa, fa), dy)));
        a_dU = _mm256_add_ps(a_dU, into_a(_mm256_mul_ps(fa, v_dx)));
        const __m256 fb2 = _mm256_add_ps(fb, fb);
        add_b(s_ax + b0, _mm256_mul_ps(fb2, _mm256_sub_ps(_mm256_setzero_ps(), dx)));
        add_b(s_ay + b0, _mm256_mul_ps(fb2, _mm256_sub_ps(_mm256_setzero_ps(), dy)));
        add_b(s_dU + b0, _mm256_mul_ps(fb, v_dx));
      } else {
        // F dx, F dy, F v_dx in float, the masses and a in double
        const __m256 Fdx = _mm256_mul_ps(F, dx), Fdy = _mm256_mul_ps(F, dy),
                     Fv = _mm256_mul_ps(F, v_dx);
        const __m256d mb_lo = low_pd(mb), mb_hi = high_pd(mb);
        const __m256d two_a = _mm256_set1_pd(2.0 * attraction), a_d = _mm256_set1_pd(attraction);
        const __m256d fa_lo = _mm256_mul_pd(a_d, mb_lo), fa_hi = _mm256_mul_pd(a_d, mb_hi);
        const __m256d fb = _mm256_set1_pd(attraction * mad);
        const __m256d Fdx_lo = low_pd(Fdx), Fdx_hi = high_pd(Fdx), Fdy_lo = low_pd(Fdy),
                      Fdy_hi = high_pd(Fdy), Fv_lo = low_pd(Fv), Fv_hi = high_pd(Fv);
        d_ax = _mm256_add_pd(d_ax, into_a4(_mm256_mul_pd(_mm256_add_pd(fa_lo, fa_lo), Fdx_lo)));
        d_ax = _mm256_add_pd(d_ax, into_a4(_mm256_mul_pd(_mm256_add_pd(fa_hi, fa_hi), Fdx_hi)));
        d_ay = _mm256_add_pd(d_ay, into_a4(_mm256_mul_pd(_mm256_add_pd(fa_lo, fa_lo), Fdy_lo)));
        d_ay = _mm256_add_pd(d_ay, into_a4(_mm256_mul_pd(_mm256_add_pd(fa_hi, fa_hi), Fdy_hi)));
        d_dU = _mm256_add_pd(d_dU, into_a4(_mm256_mul_pd(fa_lo, Fv_lo)));
        d_dU = _mm256_add_pd(d_dU, into_a4(_mm256_mul_pd(fa_hi, Fv_hi)));
        const __m256d minus_fb2 = _mm256_sub_pd(_mm256_setzero_pd(), _mm256_mul_pd(two_a, _mm256_set1_pd(mad)));
        add_b(s_ax + b0, _mm256_mul_pd(minus_fb2, Fdx_lo), _mm256_mul_pd(minus_fb2, Fdx_hi));
        add_b(s_ay + b0, _mm256_mul_pd(minus_fb2, Fdy_lo), _mm256_mul_pd(minus_fb2, Fdy_hi));
        add_b(s_dU + b0, _mm256_mul_pd(fb, Fv_lo), _mm256_mul_pd(fb, Fv_hi));
      }
      const __m256 in_h = _mm256_and_ps(_mm256_cmp_ps(r, hab, _CMP_LT_OQ), in_H);
      const int bits = _mm256_movemask_ps(in_h);
      if (bits) {  // the kernel at h_ab = H_ab / 2: 1/h = 2/H
        const __m256 inv_h = _mm256_mul_ps(two, inv_H);
        const Lucy8 kh = lucy8(r, inv_h, in_h);
        const __m256 wh = kh.w, Fh = kh.F;
        a_rho = _mm256_add_ps(a_rho, into_a(_mm256_mul_ps(mb, wh)));
        add_b(s_rho + b0, _mm256_mul_ps(ma, wh));
        alignas(32) float Fl[8];
        _mm256_store_ps(Fl, Fh);
        for (int i = 0; i < 8; ++i) {  // each lane written, the next one over it if not in h
          recorded[n_h] = {std::uint32_t(a), b0 + i, double(Fl[i])};
          n_h += bits >> i & 1;
        }
      }
    };
    if constexpr (cut == Cut::aligned) {
      const __m256i lane_bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
      for_each_block8(nb, count, [&](std::uint32_t b0, unsigned bits) {
        const __m256i set = _mm256_and_si256(_mm256_set1_epi32(int(bits)), lane_bit);
        chunk(b0, _mm256_castsi256_ps(_mm256_cmpeq_epi32(set, lane_bit)));
      });
    } else {
      for_each_chunk8(nb, count, [&](std::size_t, std::uint32_t b0, int lanes) {
        chunk(b0, _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(lanes), lane_index)));
      });
    }
    s_rho[a] += hsum(a_rho);
    s_rho_bar[a] += hsum(a_rho_bar);
    if constexpr (float_terms) {
      s_ax[a] += hsum(a_ax);
      s_ay[a] += hsum(a_ay);
      s_dU[a] += hsum(a_dU);
    } else {
      auto sum4 = [](__m256d v) {
        alignas(32) double t[4];
        _mm256_store_pd(t, v);
        return (t[0] + t[1]) + (t[2] + t[3]);
      };
      s_ax[a] += sum4(d_ax);
      s_ay[a] += sum4(d_ay);
      s_dU[a] += sum4(d_dU);
    }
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
  Sums engine(n), f32(n), f64(n);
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
  const FloatState fs(p);
  std::vector<ListedPair> shorts32, shorts64;
  std::vector<std::uint32_t> buffer;
  float_pass<true, true>(list, fs, attraction, f32, shorts32, buffer);
  float_pass<false, true>(list, fs, attraction, f64, shorts64, buffer);

  auto compare = [&](const char* label, const Sums& x, std::size_t recorded) {
    double rho = 0, rho_bar = 0, force = 0, work = 0, force_scale = 0, work_scale = 0;
    double px = 0, py = 0, ex = 0, ey = 0;
    for (std::size_t a = 0; a < n; ++a) {
      rho = std::max(rho, std::fabs(x.rho[a] - engine.rho[a]) / engine.rho[a]);
      rho_bar = std::max(rho_bar, std::fabs(x.rho_bar[a] - engine.rho_bar[a]) / engine.rho_bar[a]);
      force = std::max(force, std::hypot(x.ax[a] - engine.ax[a], x.ay[a] - engine.ay[a]));
      force_scale = std::max(force_scale, std::hypot(engine.ax[a], engine.ay[a]));
      work = std::max(work, std::fabs(x.dU[a] - engine.dU[a]));
      work_scale = std::max(work_scale, std::fabs(engine.dU[a]));
      px += p.m[a] * x.ax[a];
      py += p.m[a] * x.ay[a];
      ex += p.m[a] * engine.ax[a];
      ey += p.m[a] * engine.ay[a];
    }
    std::printf("%-10s rho %.1e  rho_bar %.1e  force %.1e  work %.1e (of the largest)  "
                "sum m a: %.1e (engine %.1e)  pairs within h %zu (engine %zu)\n",
                label, rho, rho_bar, force / force_scale, work / work_scale,
                std::hypot(px, py) / force_scale, std::hypot(ex, ey) / force_scale, recorded,
                counts.pairs_recorded);
  };
  std::printf("%zu particles after %d steps, %zu listed pairs, %zu within H, %zu within h\n", n,
              warm_steps, list.pair_count(), counts.pairs_in_range, counts.pairs_recorded);
  compare("f32 terms", f32, shorts32.size());
  compare("f64 terms", f64, shorts64.size());
  float_pass<true, false, Cut::aligned>(list, fs, attraction, f32, shorts32, buffer);
  compare("f32 blocks", f32, shorts32.size());
  float_pass<false, false, Cut::aligned>(list, fs, attraction, f64, shorts64, buffer);
  compare("f64 blocks", f64, shorts64.size());

  // Interleaved short bursts, each variant's time against the engine's in the same round (this
  // machine's speed wanders over seconds), the median of the ratios.
  struct Variant {
    const char* label;
    std::function<void()> run;
    std::vector<double> ratios;
  };
  std::vector<Variant> variants{
      {"8 floats, f32 terms, a's by b mod 8", [&] { float_pass<true, true>(list, fs, attraction, f32, shorts32, buffer); }, {}},
      {"8 floats, f64 terms, a's by b mod 4", [&] { float_pass<false, true>(list, fs, attraction, f64, shorts64, buffer); }, {}},
      {"8 floats, f32 terms, a's not by b", [&] { float_pass<true, false>(list, fs, attraction, f32, shorts32, buffer); }, {}},
      {"8 floats, f64 terms, a's not by b", [&] { float_pass<false, false>(list, fs, attraction, f64, shorts64, buffer); }, {}},
      {"8 floats, f32 terms, aligned blocks", [&] { float_pass<true, false, Cut::aligned>(list, fs, attraction, f32, shorts32, buffer); }, {}},
      {"8 floats, f64 terms, aligned blocks", [&] { float_pass<false, false, Cut::aligned>(list, fs, attraction, f64, shorts64, buffer); }, {}},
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
  std::printf("engine (4 doubles a vector): median %.1f us a pass, %.2f ns a pair within H\n",
              1e6 * e, 1e9 * e / counts.pairs_in_range);
  for (auto& v : variants) {
    std::sort(v.ratios.begin(), v.ratios.end());
    std::printf("  %-38s engine / it: median %.3f (quartiles %.3f, %.3f)\n", v.label,
                v.ratios[v.ratios.size() / 2], v.ratios[v.ratios.size() / 4],
                v.ratios[3 * v.ratios.size() / 4]);
  }
  return 0;
}
