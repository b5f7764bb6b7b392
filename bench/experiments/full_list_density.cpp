// Experiment (2026-12-23, docs/performance.md): would a full neighbour list (every pair listed
// from both sides) make the density pass faster? Each particle's sums then come from one
// branch-free loop over its neighbours that the compiler vectorises, with no write to the other
// particle (no scatter, no per-thread scratch, no reduction over threads), at the price of
// evaluating every pair twice. Measured against the engine's own density pass (half list,
// vectorised kernel stage, scalar term stage writing both particles) on the particles of the
// paper's run after 2000 steps (a formed drop), 1 thread. The default 2-D model: rho (h_ab),
// rho_bar, the cohesive force and work (H_ab = 2 h_ab).
// Not part of the build (run from the repository root after building core):
//   g++ -std=c++17 -O3 -march=x86-64-v3 -fno-math-errno -fopenmp -I. -I/usr/include/eigen3 \
//     bench/experiments/full_list_density.cpp build/core/libsphdrop_core.a -o /tmp/full_list \
//     && /tmp/full_list
#include "core/config/run_config.h"
#include "core/kernels/lucy.h"
#include "core/pair_loop.h"
#include "core/physics/cohesion.h"
#include "core/physics/summation_density.h"
#include "core/scenarios.h"
#include "core/simulation.h"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace sphdrop;
using Clock = std::chrono::steady_clock;
constexpr int D = 2;
using Kernel = LucyKernel<D>;
using Vec = Eigen::Matrix<double, D, 1>;

struct Sums {
  std::vector<double> rho, rho_bar, dUdt;
  std::vector<Vec> acc;
  explicit Sums(std::size_t n) : rho(n), rho_bar(n), dUdt(n), acc(n, Vec::Zero()) {}
};

/// The full list's density pass: a's sums from all of a's neighbours, in one vectorised loop.
void full_list_pass(const std::vector<std::uint32_t>& start, const std::vector<std::uint32_t>& nb,
                    const Particles<D>& p, double attraction, double c, Sums& out) {
  const std::size_t n = p.size();
  const double* xs = reinterpret_cast<const double*>(p.x.data());
  const double* vs = reinterpret_cast<const double*>(p.v.data());
  const double* hs = p.h.data();
  const double* ms = p.m.data();
  const double norm = Kernel::norm;
  for (std::size_t a = 0; a < n; ++a) {
    const double xa = xs[2 * a], ya = xs[2 * a + 1], vxa = vs[2 * a], vya = vs[2 * a + 1];
    const double ha = hs[a];
    double rho = 0, rho_bar = 0, ax = 0, ay = 0, dU = 0;
    const std::uint32_t* list = nb.data() + start[a];
    const std::size_t count = start[a + 1] - start[a];
#pragma omp simd reduction(+ : rho, rho_bar, ax, ay, dU)
    for (std::size_t k = 0; k < count; ++k) {
      const std::size_t b = list[k];
      const double dx = xa - xs[2 * b], dy = ya - xs[2 * b + 1];
      const double r2 = dx * dx + dy * dy;
      const double r = std::sqrt(r2);
      const double hab = 0.5 * (ha + hs[b]);
      const double inv_H = 1.0 / (c * hab), inv_h = c * inv_H;
      const double qH = r * inv_H, qh = r * inv_h;
      const double sH = qH < 1.0 ? 1.0 - qH : 0.0, sh = qh < 1.0 ? 1.0 - qh : 0.0;
      const double iH2 = inv_H * inv_H, ih2 = inv_h * inv_h;
      const double wH = norm * iH2 * (1.0 + 3.0 * qH) * sH * sH * sH;
      const double FH = -12.0 * norm * iH2 * iH2 * sH * sH;
      const double wh = norm * ih2 * (1.0 + 3.0 * qh) * sh * sh * sh;
      const double mb = ms[b];
      rho += mb * wh;
      rho_bar += mb * wH;
      const double force = 2.0 * attraction * mb * FH;
      ax += force * dx;
      ay += force * dy;
      const double v_dx = (vs[2 * b] - vxa) * dx + (vs[2 * b + 1] - vya) * dy;
      dU += attraction * mb * FH * v_dx;
    }
    out.rho[a] = rho;
    out.rho_bar[a] = rho_bar;
    out.acc[a] = Vec(ax, ay);
    out.dUdt[a] = dU;
  }
}

int main() {
  RunConfig cfg = RunConfig::from_json(
      {{"kernel", {{"dilation", 3.0}, {"adke", {{"k", 0.9}, {"sensitivity", 0.6}}}}}});
  omp_set_num_threads(1);
  Simulation<D> sim(cfg.physics, make_lattice<D>(cfg.initial));
  sim.set_uniform_temperature(cfg.initial.temperature);
  for (int s = 0; s < 2000; ++s) sim.step();
  const Particles<D>& p = sim.particles();
  const std::size_t n = p.size();
  const PhysicsParams& params = cfg.physics;
  const CohesiveRange range_H = params.cohesive_range();
  const double attraction = std::get<VanDerWaals>(params.eos).attraction();

  NeighborList<D> list;
  list.build(p.x, p.h, params.h0, range_H.c, params.neighbor_skin, params.h0);
  // the full list: each particle's half list and the mirrored pairs, sorted by index
  std::vector<std::vector<std::uint32_t>> both(n);
  for (std::size_t a = 0; a < n; ++a)
    for (const std::uint32_t b : list.neighbor_vector(a)) {
      both[a].push_back(b);
      both[b].push_back(static_cast<std::uint32_t>(a));
    }
  std::vector<std::uint32_t> start(n + 1, 0), nb;
  for (std::size_t a = 0; a < n; ++a) {
    std::sort(both[a].begin(), both[a].end());
    start[a + 1] = start[a] + static_cast<std::uint32_t>(both[a].size());
    nb.insert(nb.end(), both[a].begin(), both[a].end());
  }

  PairAccumulator acc;
  PairLists short_pairs;
  const SummationDensity<D> density{p.m.data()};
  const CohesiveDensity<D> cohesive_density{p.m.data()};
  const CohesiveForce<D> cohesion{attraction, p.v.data()};
  const PairGeometry<D> geometry{p.x, p.h, params.h0, range_H, p.m};
  using Out = PassOutputs<SmoothedDensitySum, CohesiveDensitySum, Rates<D>>;
  Sums half(n), full(n);
  auto half_pass = [&](bool record) {
    neighbor_pass<Kernel, Out>(
        acc, list, geometry, record ? PairRecord{&short_pairs} : PairRecord{},
        [&](std::size_t a, const Out& s) {
          half.rho[a] = static_cast<const SmoothedDensitySum&>(s).rho;
          half.rho_bar[a] = static_cast<const CohesiveDensitySum&>(s).rho_bar;
          const Rates<D>& r = s;
          half.acc[a] = Vec(r.acc[0], r.acc[1]);
          half.dUdt[a] = r.dUdt;
        },
        cohesive_density, cohesion, density);
  };
  half_pass(true);
  full_list_pass(start, nb, p, attraction, range_H.c, full);
  double worst = 0;
  for (std::size_t a = 0; a < n; ++a) {
    worst = std::max(worst, std::fabs(full.rho[a] - half.rho[a]) / std::fabs(half.rho[a]));
    worst = std::max(worst, std::fabs(full.rho_bar[a] - half.rho_bar[a]) / std::fabs(half.rho_bar[a]));
    worst = std::max(worst, (full.acc[a] - half.acc[a]).norm() / (1e-12 + half.acc[a].norm()));
  }
  std::printf("%zu particles, %zu half-list pairs (%.1f per particle), %zu full-list entries; "
              "largest relative difference full/half %.2e\n",
              n, list.pair_count(), double(list.pair_count()) / n, nb.size(),
              worst);
  const int reps = 4000;
  for (int round = 0; round < 2; ++round) {
    auto time = [&](const char* label, auto&& f) {
      const auto t0 = Clock::now();
      for (int i = 0; i < reps; ++i) f();
      const double s = std::chrono::duration<double>(Clock::now() - t0).count();
      std::printf("  %-40s %7.2f us per pass, %5.2f ns per listed pair\n", label, 1e6 * s / reps,
                  1e9 * s / reps / list.pair_count());
    };
    time("half list, engine pass, recording h pairs", [&] { half_pass(true); });
    time("half list, engine pass, no record", [&] { half_pass(false); });
    time("full list, fused vectorised loop", [&] { full_list_pass(start, nb, p, attraction, range_H.c, full); });
  }
  return 0;
}
