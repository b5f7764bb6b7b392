// Engine benchmark: particle-steps/s and pair evaluations/s of the fig1-adke-d3 model for
// N = 900, 1e4, 1e5 (2-D) and a 3-D lattice, on 1 and 2 threads; optionally the full
// 130,000-step paper run and the peak memory per particle. Not a test: it prints figures.
//
//   bench_engine [--steps N] [--full-run] [--memory N]
#include "core/config/run_config.h"
#include "core/diagnostics.h"
#include "core/scenarios.h"
#include "core/simulation.h"

#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

using namespace sphdrop;
using Clock = std::chrono::steady_clock;

namespace {

RunConfig model(int dimension, int side) {
  config::json j = {{"dimension", dimension},
                    {"kernel", {{"dilation", 3.0}, {"adke", {{"k", 0.9}, {"sensitivity", 0.6}}}}}};
  if (dimension == 3) {
    j["initial"] = {{"lattice", {side, side, side}}, {"spacing", 0.85}};
    j["fluid"] = {{"dof", 3}};
  } else {
    j["initial"] = {{"lattice", {side, side}}};
  }
  return RunConfig::from_json(j);
}

template <int D>
void measure_case(const char* label, const RunConfig& cfg, int steps) {
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    Simulation<D> sim(cfg.physics, make_lattice<D>(cfg.initial));
    sim.set_uniform_temperature(cfg.initial.temperature);
    for (int s = 0; s < 5; ++s) sim.step();  // warm-up: buffers reach their size
    const std::size_t n = sim.particles().size();
    double pairs_H = 0, pairs_h = 0;
    const auto t0 = Clock::now();
    for (int s = 0; s < steps; ++s) {
      sim.step();
      pairs_H += sim.pairs_within_H();
      pairs_h += sim.pairs_within_h();
    }
    const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("| %-22s | %8zu | %d | %6d | %10.3g | %10.3g | %5.1f | %5.1f | %8.3f |\n", label,
                n, threads, steps, steps * double(n) / secs, pairs_H / secs,
                2 * pairs_h / steps / n + 1, 2 * pairs_H / steps / n + 1, 1e6 * secs / steps / n);
  }
}

int full_run() {
  RunConfig cfg = model(2, 30);
  const auto t0 = Clock::now();
  Simulation<2> sim(cfg.physics, make_lattice<2>(cfg.initial));
  sim.set_uniform_temperature(0.2);
  const double e0 = measure(sim).e_total;
  double ke_max = 0;
  for (long s = 0; s < cfg.steps; ++s) {
    sim.step();
    if (s % 100 == 0) ke_max = std::max(ke_max, measure(sim).e_kinetic);
  }
  const double secs = std::chrono::duration<double>(Clock::now() - t0).count();
  const Diagnostics d = measure(sim);
  std::printf("full fig1-adke-d3 run: %ld steps of 900 particles on %d threads in %.1f s "
              "(%.3g particle-steps/s); |E - E0| = %.3g = %.2e of KE_max; a/b %.4f, T %.4f\n",
              cfg.steps, omp_get_max_threads(), secs, cfg.steps * 900.0 / secs,
              std::fabs(d.e_total - e0), std::fabs(d.e_total - e0) / ke_max, d.aspect_ratio,
              d.t_mean);
  return 0;
}

int memory(int n) {
  const int side = static_cast<int>(std::lround(std::sqrt(double(n))));
  RunConfig cfg = model(2, side);
  Simulation<2> sim(cfg.physics, make_lattice<2>(cfg.initial));
  sim.set_uniform_temperature(0.2);
  for (int s = 0; s < 20; ++s) sim.step();
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const double bytes = u.ru_maxrss * 1024.0;
  std::printf("peak memory at N = %d (2-D): %.1f MB, %.0f bytes per particle (process total)\n",
              side * side, bytes / 1e6, bytes / (side * double(side)));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int steps = 200;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--full-run")) return full_run();
    if (!std::strcmp(argv[i], "--memory") && i + 1 < argc) return memory(std::atoi(argv[i + 1]));
    if (!std::strcmp(argv[i], "--steps") && i + 1 < argc) steps = std::atoi(argv[++i]);
  }
  std::printf("| case | N | threads | steps | particle-steps/s | pair evaluations/s (H) | "
              "neighbours in h | neighbours in H | us per particle-step |\n"
              "|---|---|---|---|---|---|---|---|---|\n");
  measure_case<2>("2-D 30x30 (paper)", model(2, 30), steps * 10);
  measure_case<2>("2-D 100x100", model(2, 100), steps);
  measure_case<2>("2-D 316x316", model(2, 316), std::max(steps / 10, 10));
  measure_case<3>("3-D 20x20x20", model(3, 20), std::max(steps / 4, 10));
  return 0;
}
