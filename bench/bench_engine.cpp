// Engine benchmark: particle-steps/s and pair evaluations/s of the fig1-adke-d3 model for
// N = 900, 1e4, 1e5 (2-D) and a 3-D lattice, on 1 and 2 threads; optionally the full
// 130,000-step paper run and the peak memory per particle; or the cost of one configuration
// against another, measured in one process (--versus). Not a test: it prints figures.
//
//   bench_engine [--steps N] [--full-run] [--memory N]
//   bench_engine --versus CONFIG.json --set KEY=VALUE... [--threads T] [--bursts B]
//                [--burst-steps S]
//
// It waits at OpenMP barriers as `sphdrop run` does (core/run/openmp_waiting.h: the short spin
// unless OMP_WAIT_POLICY or GOMP_SPINCOUNT is set), so its 2-thread figures are the product's.
#include "core/config/run_config.h"
#include "core/diagnostics.h"
#include "core/run/openmp_waiting.h"
#include "core/scenarios.h"
#include "core/simulation.h"

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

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

/// The q-quantile of v, linear between order statistics.
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(at);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}
double median(const std::vector<double>& v) { return quantile(v, 0.5); }

/// Run A (the configuration) and run B (the same with the assignments) side by side: advanced
/// in alternating bursts of burst_steps steps, each burst timed. Prints the best and the median
/// burst of each and the median of the B/A ratios of the bursts taken one after the other: on a
/// machine whose speed wanders over seconds (this project's), consecutive bursts a tenth of a
/// second apart see the same speed, so that ratio is steadier than one of whole runs.
template <int D>
int versus(const RunConfig& a, const RunConfig& b, int bursts, int burst_steps) {
  Simulation<D> sim_a(a.physics, make_lattice<D>(a.initial));
  Simulation<D> sim_b(b.physics, make_lattice<D>(b.initial));
  sim_a.set_uniform_temperature(a.initial.temperature);
  sim_b.set_uniform_temperature(b.initial.temperature);
  auto burst = [&](Simulation<D>& sim) {
    const auto t0 = Clock::now();
    for (int s = 0; s < burst_steps; ++s) sim.step();
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  burst(sim_a);  // warm-up: buffers reach their size
  burst(sim_b);
  std::vector<double> ta, tb, ratio;
  for (int k = 0; k < bursts; ++k) {  // A then B, then B then A: neither always goes first
    const bool a_first = k % 2 == 0;
    const double first = burst(a_first ? sim_a : sim_b), second = burst(a_first ? sim_b : sim_a);
    ta.push_back(a_first ? first : second);
    tb.push_back(a_first ? second : first);
    ratio.push_back(tb.back() / ta.back());
  }
  const double per_step = 1e6 / burst_steps;
  const double best_a = quantile(ta, 0.0), best_b = quantile(tb, 0.0);
  std::printf("%d threads, %d bursts of %d steps: A best %.1f us a step, median %.1f; B best %.1f, "
              "median %.1f; B/A: median of burst ratios %.3f (quartiles %.3f, %.3f), of best "
              "bursts %.3f\n",
              omp_get_max_threads(), bursts, burst_steps, per_step * best_a, per_step * median(ta),
              per_step * best_b, per_step * median(tb), median(ratio), quantile(ratio, 0.25),
              quantile(ratio, 0.75), best_b / best_a);
  return 0;
}

int versus_main(int argc, char** argv) {
  std::string path;
  std::vector<std::string> sets;
  int bursts = 40, burst_steps = 200;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--versus") path = value();
    else if (arg == "--set") sets.push_back(value());
    else if (arg == "--threads") omp_set_num_threads(std::max(1, std::atoi(value().c_str())));
    else if (arg == "--bursts") bursts = std::max(2, std::atoi(value().c_str()));
    else if (arg == "--burst-steps") burst_steps = std::max(1, std::atoi(value().c_str()));
    else throw std::runtime_error("unknown option " + arg);
  }
  const config::json doc = config::read_json_file(path);
  config::json changed = doc;
  for (const auto& s : sets) config::apply_override(changed, s);
  const RunConfig a = RunConfig::from_json(doc), b = RunConfig::from_json(changed);
  if (a.physics.dimension != b.physics.dimension)
    throw std::runtime_error("--set may not change the dimension");
  return a.physics.dimension == 3 ? versus<3>(a, b, bursts, burst_steps)
                                  : versus<2>(a, b, bursts, burst_steps);
}

}  // namespace

int main(int argc, char** argv) {
  sphdrop::choose_openmp_waiting(argv);  // the product's short spin (sphdrop run does the same)
  int steps = 200;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--versus")) {
      try {
        return versus_main(argc, argv);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_engine --versus: %s\n", e.what());
        return 2;
      }
    }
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
