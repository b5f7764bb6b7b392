// The validation studies (examples/studies/, docs/validation.md) at small size, so that a physics
// regression fails CI: each test runs the presets the studies use, through the same run driver
// and analysis code, on a 400-particle 2-D drop or a 512-particle 3-D drop, and asserts the
// study's key numbers within stated tolerances. CTest label `validation`; cost in
// docs/validation.md ("Tests").
//
// Two kinds of bounds: against theory (how far the model is allowed to be from the linear drop
// theory at this size: the studies show why it is not closer) and against the measured value
// (a regression band, much tighter, that a change of the physics must move out of).
#include "core/analysis/capillary_theory.h"
#include "core/analysis/drop_state.h"
#include "core/analysis/oscillation_fit.h"
#include "core/config/run_config.h"
#include "core/config/schema.h"
#include "core/run/run_driver.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

using namespace sphdrop;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sphdrop-validation-" + name);
  fs::remove_all(dir);
  return dir;
}

/// Runs an example preset with `--set`-style overrides into a fresh directory.
RunConfig preset(const std::string& file, const std::vector<std::string>& sets) {
  config::json doc = config::read_json_file(std::string(SPHDROP_SOURCE_DIR) + "/examples/" + file);
  for (const auto& s : sets) config::apply_override(doc, s);
  return RunConfig::from_json(doc);
}

fs::path run(const std::string& name, const RunConfig& cfg) {
  const fs::path dir = fresh_dir(name);
  const RunResult r = run_simulation(cfg, dir, {});
  INFO(name << ": " << r.message);
  REQUIRE(r.status == RunStatus::Completed);
  return dir;
}

struct Series {
  std::vector<double> t, D;
};

Series deformation(const fs::path& dir) {
  const auto table = analysis::read_csv((dir / "energy.csv").string());
  return {table.column("time"), table.column("deformation")};
}

/// A 20 x 20 drop of the paper's kernel (ADKE D = 3, k = 0.9, eps = 0.6), eta = 1, zeta = 1 (to
/// damp the acoustic breathing), formed to t = 120; sigma etc. averaged over t = 60-120.
struct SmallDrop {
  fs::path dir;
  RunConfig cfg;
  analysis::DropAverages avg;
};

SmallDrop form_small_drop(const std::string& name) {
  SmallDrop d;
  d.cfg = preset("fig1-adke-d3.json",
                 {"initial.lattice=[20,20]", "fluid.bulk_viscosity=1", "time.steps=24000",
                  "output.frames=false", "output.snapshot_every=200", "output.energy_every=200",
                  "output.checkpoint_every=0"});
  d.dir = run(name, d.cfg);
  d.avg = analysis::average_states(
      analysis::measure_snapshots(d.dir, d.cfg.physics, 0.75, 0.1875, 60.0, 120.0));
  return d;
}

/// The figure-2 release preset from a checkpoint, with overrides.
RunConfig release(const fs::path& from, std::vector<std::string> sets) {
  sets.insert(sets.begin(), {"initial.from_checkpoint=" + (from / "checkpoint.bin").string(),
                             "output.frames=false", "output.snapshot_every=0",
                             "output.energy_every=20", "output.checkpoint_every=0"});
  return preset("fig2-oscillation.json", sets);
}

}  // namespace

TEST_CASE("400-particle drop: Laplace sigma, capillary frequency and viscous damping",
          "[validation]") {
  const SmallDrop drop = form_small_drop("drop20");
  const double sigma = drop.avg.sigma_virial.mean, rho = drop.avg.rho_core.mean;
  const double R = drop.avg.radius.mean;
  INFO("sigma " << sigma << " +- " << drop.avg.sigma_virial.std_error << ", rho " << rho
                << ", R " << R << ", T " << drop.avg.T_core.mean);
  // the surface tension of the paper's model at this size (study 1 / 3: 2.22 at 900 particles)
  CHECK(sigma == Approx(2.08).margin(0.10));
  CHECK(drop.avg.sigma_virial.std_error < 0.02);
  CHECK(R == Approx(8.33).margin(0.02));

  // n = 2 oscillation released from a/b = 1.2 at eta = 0.012, fitted over t = 0-120
  const fs::path low = run("osc20-eta0.012", release(drop.dir, {"initial.aspect_ratio=1.2",
                                                                "time.steps=24000"}));
  const Series s = deformation(low);
  const auto fit = analysis::fit_oscillation(s.t, s.D, analysis::Envelope::Exponential);
  REQUIRE(fit.ok);
  const double omega_th = analysis::theory::capillary_frequency(2, 2, sigma, rho, R);
  INFO("period " << fit.period << " +- " << fit.period_error << ", theory " << 2 * M_PI / omega_th
                 << ", gamma " << fit.damping << " +- " << fit.damping_error);
  // against theory: the small drop oscillates faster than omega^2 = 6 sigma/(rho R^3) with its
  // virial sigma (docs/validation.md, study 1); allowed 0.95-1.30
  CHECK(fit.omega / omega_th > 0.95);
  CHECK(fit.omega / omega_th < 1.30);
  // regression band: the measured period within 5 %
  CHECK(fit.period == Approx(49.0).epsilon(0.05));

  // viscous damping: gamma(eta = 1) - gamma(eta = 0.012) against 4 (Delta eta)/(rho R^2)
  const fs::path high = run("osc20-eta1", release(drop.dir, {"initial.aspect_ratio=1.2",
                                                             "fluid.shear_viscosity=1",
                                                             "time.steps=24000"}));
  const Series sh = deformation(high);
  const auto fit_high = analysis::fit_oscillation(sh.t, sh.D, analysis::Envelope::Exponential);
  REQUIRE(fit_high.ok);
  const double gamma_th = analysis::theory::viscous_damping_rate(2, 2, (1.0 - 0.012) / rho, R);
  INFO("gamma(eta = 1) " << fit_high.damping << " +- " << fit_high.damping_error
                         << ", viscous theory for the difference " << gamma_th);
  CHECK(fit_high.damping - fit.damping > 0.5 * gamma_th);
  CHECK(fit_high.damping - fit.damping < 2.0 * gamma_th);
}

TEST_CASE("400-particle drop: the oscillation converges at second order in dt", "[validation]") {
  const SmallDrop drop = form_small_drop("drop20-dt");
  // release once (one step), then follow the released state with dt, dt/2, dt/4 to t = 20
  const fs::path released = run("dt20-release", release(drop.dir, {"initial.aspect_ratio=1.2",
                                                                   "time.steps=1"}));
  std::vector<Series> by_dt;
  for (int f : {1, 2, 4}) {
    const std::string steps = std::to_string(4000 * f), every = std::to_string(20 * f);
    by_dt.push_back(deformation(run("dt20-" + std::to_string(f),
                                    release(released, {"initial.aspect_ratio=1",
                                                       "time.dt=" + std::to_string(0.005 / f),
                                                       "time.steps=" + steps,
                                                       "output.energy_every=" + every}))));
  }
  // the three runs sample the same times: rms of D(dt) - D(dt/4) and D(dt/2) - D(dt/4)
  REQUIRE(by_dt[0].D.size() == by_dt[2].D.size());
  double e1 = 0, e2 = 0;
  for (std::size_t i = 0; i < by_dt[2].D.size(); ++i) {
    e1 += std::pow(by_dt[0].D[i] - by_dt[2].D[i], 2);
    e2 += std::pow(by_dt[1].D[i] - by_dt[2].D[i], 2);
  }
  const double ratio = std::sqrt(e1 / e2);
  INFO("rms differences " << std::sqrt(e1 / by_dt[2].D.size()) << ", "
                          << std::sqrt(e2 / by_dt[2].D.size()) << ", ratio " << ratio);
  // second order: 2^2 + 1 = 5; first order would give 3
  CHECK(ratio > 4.0);
  CHECK(ratio < 6.0);
}

TEST_CASE("512-particle 3-D drop: Laplace 2 sigma / R", "[validation]") {
  const RunConfig cfg = preset("drop3d.json", {"initial.lattice=[8,8,8]", "fluid.bulk_viscosity=1",
                                               "time.steps=12000", "output.frames=false",
                                               "output.snapshot_every=200",
                                               "output.checkpoint_every=0"});
  const fs::path dir = run("drop3d-8", cfg);
  const auto avg = analysis::average_states(
      analysis::measure_snapshots(dir, cfg.physics, 0.85, 0.2125, 30.0, 60.0));
  INFO("3-D sigma " << avg.sigma_virial.mean << " +- " << avg.sigma_virial.std_error << ", R "
                    << avg.radius.mean << ", P " << avg.pressure_virial.mean);
  CHECK(avg.sigma_virial.mean > 0.5);
  CHECK(avg.sigma_virial.mean < 4.0);
}
