// Experiment (2026-12-24, docs/performance.md): coded neighbour lists take about a fifth of
// the bytes of indices at a lattice's start, because a lattice's rows are runs of consecutive
// indices. How much of that survives as the cube pulls itself into a drop and its particles
// move? Runs examples/drop3d.json's model from a SIDE^3 lattice and, every EVERY steps, builds
// the list of the current positions both ways and prints the bytes per particle.
// Not part of the build (run from the repository root after building core):
//   g++ -std=c++17 -O3 -march=x86-64-v3 -fno-math-errno -fopenmp -I. -I/usr/include/eigen3 \
//     bench/experiments/coded_list_aging.cpp build/core/libsphdrop_core.a -o /tmp/aging \
//     && OMP_NUM_THREADS=2 /tmp/aging 20 4000 500
#include "core/config/run_config.h"
#include "core/neighbors/neighbor_list.h"
#include "core/scenarios.h"
#include "core/simulation.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>

using namespace sphdrop;

int main(int argc, char** argv) {
  const int side = argc > 1 ? std::atoi(argv[1]) : 20;
  const long steps = argc > 2 ? std::atol(argv[2]) : 4000;
  const long every = argc > 3 ? std::atol(argv[3]) : 500;
  std::ifstream in("examples/drop3d.json");
  config::json doc = config::json::parse(in);
  doc["initial"]["lattice"] = {side, side, side};
  const RunConfig cfg = RunConfig::from_json(doc);
  Simulation<3> sim(cfg.physics, make_lattice<3>(cfg.initial));
  sim.set_uniform_temperature(cfg.initial.temperature);
  const double n = static_cast<double>(sim.particles().size());
  const PhysicsParams& ph = cfg.physics;
  std::printf("step  pairs/particle  indices B/particle  coded B/particle  ratio\n");
  for (long s = 0;; ++s) {
    if (s % every == 0) {
      const auto& p = sim.particles();
      NeighborList<3> indices, coded;
      coded.set_storage(NeighborList<3>::Storage::Coded);
      indices.build(p.x, p.h, ph.h0, ph.cohesion_range, ph.neighbor_skin, ph.h0);
      coded.build(p.x, p.h, ph.h0, ph.cohesion_range, ph.neighbor_skin, ph.h0);
      std::printf("%5ld  %14.1f  %18.1f  %16.1f  %5.3f\n", s, indices.pair_count() / n,
                  indices.bytes() / n, coded.bytes() / n,
                  static_cast<double>(coded.bytes()) / static_cast<double>(indices.bytes()));
      std::fflush(stdout);
    }
    if (s == steps) break;
    sim.step();
  }
}
