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
#include "core/io/energy_table.h"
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

// measured values the regression bands are centred on (docs/validation.md, "Tests")
constexpr double SIGMA_400 = 2.13;   // virial sigma of the 20 x 20 drop, t = 40-80
// n = 2 release from a/b = 1.2 at eta = 0.012: the first extremum of D (half a period) and the
// amplitude kept there. Both are the same within 1 % for releases of this drop from different
// preparations (t = 18.3-18.5, D1/D0 = -0.81), while a fit of the whole D(t) scatters by 15 %
// between them (50 and 58): the drop's later motion depends on its particle arrangement
// (docs/validation.md, study 1)
constexpr double T1_400 = 18.4;
constexpr double D1_OVER_D0_400 = -0.81;
constexpr double SIGMA_3D_512 = 2.10;  // virial sigma (2 sigma / R) of the 8^3 drop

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
  const auto table = io::EnergyTable::read(dir / "energy.csv");
  return {table.column("time"), table.column("deformation")};
}

/// A 20 x 20 drop of the paper's kernel (ADKE D = 3, k = 0.9, eps = 0.6), eta = 1, zeta = 1 (to
/// damp the acoustic breathing), formed to t = 80; sigma etc. averaged over t = 40-80. The energy
/// form is pinned (the bands were measured with it), so a change of the default does not move them.
struct SmallDrop {
  fs::path dir;
  RunConfig cfg;
  analysis::DropAverages avg;
};

SmallDrop form_small_drop(const std::string& name) {
  SmallDrop d;
  d.cfg = preset("fig1-adke-d3.json",
                 {"initial.lattice=[20,20]", "fluid.bulk_viscosity=1", "time.steps=16000",
                  "physics.energy_form=\"symmetric\"",
                  "output.frames=false", "output.snapshot_every=200", "output.energy_every=200",
                  "output.checkpoint_every=0"});
  d.dir = run(name, d.cfg);
  d.avg = analysis::average_states(
      analysis::measure_snapshots(d.dir, d.cfg.physics, 0.75, 0.1875, 40.0, 80.0));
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

TEST_CASE("400-particle drop: Laplace sigma, capillary frequency, second order in dt",
          "[validation]") {
  const SmallDrop drop = form_small_drop("drop20");
  const double sigma = drop.avg.sigma_virial.mean, rho = drop.avg.rho_core.mean;
  const double R = drop.avg.radius.mean;
  INFO("sigma " << sigma << " +- " << drop.avg.sigma_virial.std_error << ", rho " << rho
                << ", R " << R << ", T " << drop.avg.T_core.mean);
  // the surface tension of the model at this size (2.22 at 900 particles: study 3)
  CHECK(sigma == Approx(SIGMA_400).margin(0.10));
  CHECK(drop.avg.sigma_virial.std_error < 0.03);
  CHECK(R == Approx(8.33).margin(0.02));

  // n = 2 oscillation released from a/b = 1.2 at eta = 0.012 (eq. 16 in 60 increments, one
  // step), then followed to t = 25 at dt, dt/2 and dt/4
  const fs::path released = run("osc20-release", release(drop.dir, {"initial.aspect_ratio=1.2",
                                                                    "time.steps=1"}));
  std::vector<Series> by_dt;
  for (int f : {1, 2, 4}) {
    const long steps = 5000 * f;
    by_dt.push_back(deformation(run(
        "osc20-dt" + std::to_string(f),
        release(released, {"initial.aspect_ratio=1", "time.dt=" + std::to_string(0.005 / f),
                           "time.steps=" + std::to_string(steps),
                           "output.energy_every=" + std::to_string(20 * f)}))));
  }
  const Series& s = by_dt[0];
  const auto osc = analysis::oscillation(s.t, s.D);
  REQUIRE(!osc.extrema.empty());
  const double t1 = osc.extrema[0][0], ratio1 = osc.extrema[0][1] / s.D.front();
  const double half_period_th = M_PI / analysis::theory::capillary_frequency(2, 2, sigma, rho, R);
  INFO("first extremum t = " << t1 << ", D1/D0 = " << ratio1 << "; capillary half-period "
                             << half_period_th);
  // against theory: the first half-period is 0.64 of the capillary one, pi sqrt(rho R^3 /
  // (6 sigma)) with the drop's virial sigma (0.83 at 900 particles); allowed 0.5-0.8
  CHECK(t1 / half_period_th > 0.5);
  CHECK(t1 / half_period_th < 0.8);
  // regression bands: t1 within 5 %, D1/D0 within 0.05
  CHECK(t1 == Approx(T1_400).epsilon(0.05));
  CHECK(ratio1 == Approx(D1_OVER_D0_400).margin(0.05));

  // time step: rms of D(dt) - D(dt/4) and D(dt/2) - D(dt/4) over t = 0-25 (the same sample
  // times); an error C dt^p gives the ratio 2^p + 1: 5 at second order, 3 at first
  const std::size_t n = by_dt[2].D.size();
  REQUIRE(by_dt[0].D.size() == n);
  REQUIRE(by_dt[1].D.size() == n);
  double e1 = 0, e2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    e1 += std::pow(by_dt[0].D[i] - by_dt[2].D[i], 2);
    e2 += std::pow(by_dt[1].D[i] - by_dt[2].D[i], 2);
  }
  const double ratio = std::sqrt(e1 / e2);
  INFO("rms differences " << std::sqrt(e1 / n) << ", " << std::sqrt(e2 / n) << ", ratio " << ratio);
  CHECK(ratio > 4.0);
  CHECK(ratio < 6.0);
}

TEST_CASE("512-particle 3-D drop: Laplace 2 sigma / R", "[validation]") {
  const RunConfig cfg = preset("drop3d.json", {"initial.lattice=[8,8,8]", "fluid.bulk_viscosity=1",
                                               "physics.energy_form=\"symmetric\"",
                                               "time.steps=12000", "output.frames=false",
                                               "output.snapshot_every=200",
                                               "output.checkpoint_every=0"});
  const fs::path dir = run("drop3d-8", cfg);
  const auto avg = analysis::average_states(
      analysis::measure_snapshots(dir, cfg.physics, 0.85, 0.2125, 30.0, 60.0));
  INFO("3-D sigma " << avg.sigma_virial.mean << " +- " << avg.sigma_virial.std_error << ", R "
                    << avg.radius.mean << ", P " << avg.pressure_virial.mean);
  // the 3-D surface tension agrees with the 2-D one of the same model (2.1-2.2) although R is
  // only 4.1 against H = 4.6; regression band 5 %
  CHECK(avg.sigma_virial.mean == Approx(SIGMA_3D_512).epsilon(0.05));
  CHECK(avg.sigma_virial.std_error < 0.05);
}
