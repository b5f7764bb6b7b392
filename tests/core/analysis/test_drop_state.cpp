// Measurements of a drop state re-evaluated by the engine: the pair-virial pressure against
// the equation of state where the fluid is homogeneous, and the snapshot round trip.
#include "core/analysis/drop_state.h"
#include "core/config/run_config.h"
#include "core/run/run_driver.h"
#include "core/scenarios.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

using namespace sphdrop;

namespace {

PhysicsParams fixed_kernel() {
  PhysicsParams p = RunConfig::defaults().physics;
  p.h0 = 2.25;  // D = 3, spacing 0.75, k = 1, eps = 0
  p.neighbor_skin = 0.2;
  return p;
}

Simulation<2> lattice(int side, const PhysicsParams& params) {
  InitialOptions in = RunConfig::defaults().initial;
  in.lattice = {side, side};
  Simulation<2> sim(params, make_lattice<2>(in));
  sim.set_uniform_temperature(0.2);
  return sim;
}

}  // namespace

TEST_CASE("virial pressure of a homogeneous interior is the EOS pressure p + p_co",
          "[analysis][drop_state]") {
  // In a uniform fluid at rest sum_b m_b r_ab . grad W_ab = -d rho (integration by parts), so
  // the pair virial of the stress gives p and that of the cohesive force -a rho rho_bar: the
  // virial pressure of a region far from the surface is the EOS value. A 44 x 44 lattice: the
  // core r < R/2 = 9.5 plus the cohesive range 4.5 stays inside the square's half-width 16.5.
  const Simulation<2> sim = lattice(44, fixed_kernel());
  const auto s = analysis::measure_drop(sim, 0.75, 0.1875);
  CHECK(s.pressure_eos == Approx(3.2864 - 6.3221).epsilon(2e-3));  // V7: the lattice's bulk state
  CHECK(s.pressure_virial == Approx(s.pressure_eos).epsilon(0.01));
  CHECK(s.rho_core == Approx(1.78299).epsilon(1e-4));
  CHECK(s.T_core == Approx(0.2).epsilon(1e-9));
  CHECK(s.sigma_virial == Approx(s.pressure_virial * s.radius));
  // the equimolar radius: the disc of the square's area (side 44 x 0.75), since the core's
  // summation density is the lattice's number density 1/0.75^2 to 0.3 %
  CHECK(s.radius_equimolar == Approx(33.0 / std::sqrt(M_PI)).epsilon(3e-3));
  CHECK(s.sigma_virial_equimolar == Approx(s.pressure_virial * s.radius_equimolar));
}

TEST_CASE("a snapshot re-evaluates to the state it was taken from", "[analysis][drop_state]") {
  PhysicsParams params = fixed_kernel();
  params.adke_k = 0.9, params.adke_eps = 0.6;
  Simulation<2> sim = lattice(12, params);
  for (int i = 0; i < 20; ++i) sim.step();
  sim.refresh();  // the step's last evaluation was at the predicted velocities and energies
  const auto& p = sim.particles();
  io::Snapshot snap;
  snap.time = sim.time();
  snap.step = sim.step_count();
  const std::size_t n = p.size();
  snap.points.assign(3 * n, 0.0);
  io::PointArray v{"velocity", 3, std::vector<double>(3 * n, 0.0), false};
  io::PointArray U{"internal_energy", 1, p.U, false}, m{"mass", 1, p.m, false};
  io::PointArray id{"id", 1, std::vector<double>(p.id.begin(), p.id.end()), true};
  for (std::size_t a = 0; a < n; ++a)
    for (int d = 0; d < 2; ++d) snap.points[3 * a + d] = p.x[a][d], v.values[3 * a + d] = p.v[a][d];
  snap.arrays = {v, U, m, id};
  const auto direct = analysis::measure_drop(sim, 0.75, 0.1875);
  const auto again = analysis::measure_snapshot<2>(snap, params, 0.75, 0.1875);
  CHECK(again.time == direct.time);
  CHECK(again.pressure_virial == Approx(direct.pressure_virial).epsilon(1e-12));
  CHECK(again.T_core == Approx(direct.T_core).epsilon(1e-12));
  CHECK(again.radius == Approx(direct.radius).epsilon(1e-14));
  // a snapshot without internal energies is refused with the array named
  snap.arrays = {v, m, id};
  CHECK_THROWS_WITH(analysis::measure_snapshot<2>(snap, params, 0.75, 0.1875),
                    Catch::Contains("internal_energy"));
}

TEST_CASE("the snapshots of a run in a time window, and their averages", "[analysis][drop_state]") {
  config::json doc = {{"initial", {{"lattice", {10, 10}}}},
                      {"kernel", {{"adke", {{"k", 0.9}, {"sensitivity", 0.6}}}}},
                      {"time", {{"steps", 100}}},
                      {"output",
                       {{"energy_every", 10}, {"snapshot_every", 20}, {"frame_every", 0},
                        {"checkpoint_every", 0}, {"frames", false}}}};
  const RunConfig cfg = RunConfig::from_json(doc);
  const auto dir = std::filesystem::temp_directory_path() / "sphdrop-test-drop-window";
  std::filesystem::remove_all(dir);
  REQUIRE(run_simulation(cfg, dir, {}).status == RunStatus::Completed);
  // snapshots at t = 0, 0.1, ..., 0.5; the window [0.15, 0.45] holds 0.2, 0.3, 0.4
  const auto states = analysis::measure_snapshots(dir, cfg.physics, 0.75, 0.1875, 0.15, 0.45);
  REQUIRE(states.size() == 3);
  CHECK(states[0].time == Approx(0.2));
  CHECK(states[2].time == Approx(0.4));
  CHECK(analysis::measure_snapshots(dir, cfg.physics, 0.75, 0.1875, 0, -1).size() == 6);
  const auto avg = analysis::average_states(states);
  CHECK(avg.states == 3);
  CHECK(avg.from == Approx(0.2));
  double mean = 0;
  for (const auto& s : states) mean += s.sigma_virial / 3;
  CHECK(avg.sigma_virial.mean == Approx(mean));
  CHECK(avg.radius.mean > 0);
}

TEST_CASE("3-D extents are those of the liquid in the x-y plane, without stray vapour",
          "[analysis][drop_state]") {
  // a round 12^3 lattice stretched by eq. 16 (x / s, y s): the extents' a/b is s^2 exactly;
  // one particle far out on the x axis, alone (its density is its own, ~0), is left out
  InitialOptions in = RunConfig::defaults().initial;
  in.lattice = {12, 12, 12};
  in.shape = LatticeShape::Round;
  in.spacing = 0.85;
  Particles<3> p = make_lattice<3>(in);
  const double s = 1.1;
  stretch(p, s);
  const std::size_t n = p.size();
  p.resize(n + 1);
  p.x[n] = Particles<3>::Vec(40.0, 0.0, 0.0);
  p.m[n] = in.mass;
  p.id[n] = static_cast<std::int64_t>(n);
  PhysicsParams params = RunConfig::defaults().physics;
  params.dimension = 3;
  params.h0 = 3 * 0.85;
  params.neighbor_skin = 0.2;
  Simulation<3> sim(params, std::move(p));
  sim.set_uniform_temperature(0.2);
  const auto state = analysis::measure_drop(sim, 0.85, 0.2);
  const double half_x = 5.5 * 0.85 / s, half_y = 5.5 * 0.85 * s;  // the outermost sites
  CHECK(state.extents.semi_major == Approx(half_y).epsilon(1e-12));
  CHECK(state.extents.semi_minor == Approx(half_x).epsilon(1e-12));
  CHECK(state.extents.aspect_ratio == Approx(s * s).epsilon(1e-12));
}
