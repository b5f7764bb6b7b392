// Experiment (2026-12-24, docs/performance.md, "Four pairs at a time"): how a particle's
// sorted neighbour list falls into runs of consecutive indices as the paper's lattice pulls
// itself into a drop, which bounds what the lane passes (core/lane_pair_pass.h) get from four
// consecutive neighbours per SIMD vector. Every EVERY steps of examples/fig1-adke-d3.json it
// builds the list of the current state and prints the listed pairs, the runs, the mean run,
// the lanes used in chunks of four cut from each run's start, and the aligned blocks of four
// indices (4k .. 4k + 3) the list touches.
// Not part of the build (run from the repository root after building core):
//   g++ -std=c++17 -O3 -march=x86-64-v3 -fno-math-errno -fopenmp -I. -I/usr/include/eigen3 \
//     bench/experiments/neighbor_runs.cpp build/core/libsphdrop_core.a -o /tmp/runs \
//     && OMP_NUM_THREADS=2 /tmp/runs 60000 10000
#include "core/config/run_config.h"
#include "core/neighbors/neighbor_list.h"
#include "core/scenarios.h"
#include "core/simulation.h"
#include <cstdio>
#include <cstdlib>
#include <fstream>
using namespace sphdrop;
int main(int argc, char** argv) {
  const long steps = argc > 1 ? std::atol(argv[1]) : 40000;
  const long every = argc > 2 ? std::atol(argv[2]) : 10000;
  std::ifstream in("examples/fig1-adke-d3.json");
  config::json doc = config::json::parse(in);
  const RunConfig cfg = RunConfig::from_json(doc);
  Simulation<2> sim(cfg.physics, make_lattice<2>(cfg.initial));
  sim.set_uniform_temperature(cfg.initial.temperature);
  const PhysicsParams& ph = cfg.physics;
  std::printf("step  pairs/particle  runs/particle  mean run  lanes used  aligned blocks/particle\n");
  for (long s = 0;; ++s) {
    if (s % every == 0) {
      const auto& p = sim.particles();
      NeighborList<2> L;
      L.build(p.x, p.h, ph.h0, ph.cohesion_range, ph.neighbor_skin, ph.h0);
      std::vector<std::uint32_t> buf(10000);
      double pairs = 0, runs = 0, issued = 0, grp = 0;
      for (std::size_t a = 0; a < p.size(); ++a) {
        std::size_t c = L.count(a);
        const std::uint32_t* nb = L.neighbors(a, buf.data());
        pairs += c;
        std::size_t k = 0;
        while (k < c) {
          std::size_t e = k + 1;
          while (e < c && nb[e] == nb[e - 1] + 1) ++e;
          runs += 1; issued += 4 * ((e - k + 3) / 4);
          k = e;
        }
        for (std::size_t k = 0; k < c; ++k) { grp += (k == 0 || (nb[k] >> 2) != (nb[k-1] >> 2)); }
      }
      double n = p.size();
      std::printf("%5ld  %14.1f  %13.1f  %8.2f  %10.3f  %23.2f\n", s, pairs / n, runs / n, pairs / runs,
                  pairs / issued, grp / n);
      std::fflush(stdout);
    }
    if (s == steps) break;
    sim.step();
  }
}
