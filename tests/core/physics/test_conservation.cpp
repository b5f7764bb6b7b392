// Whole-step invariants: momentum at round-off, energy within the integrator's error, D4
// symmetry of the square, relabelling invariance, a 3-D lattice drop, blow-up detection.
#include "core/diagnostics.h"
#include "core/kernels/kernels.h"
#include "lattice_fixture.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>
#include <random>

using namespace sphdrop;
using namespace sphdrop::testing;

namespace {

struct Drift {
  double momentum = 0, energy = 0, ke_max = 0, com = 0, symmetry = 0;
};

template <int D>
Drift run_steps(Simulation<D>& sim, int steps) {
  const Diagnostics d0 = measure(sim);
  Drift drift;
  for (int s = 0; s < steps; ++s) {
    sim.step();
    const Diagnostics d = measure(sim);
    double mom = 0, com = 0;
    for (int i = 0; i < 3; ++i) {
      mom = std::max(mom, std::abs(d.momentum[i]));
      com = std::max(com, std::abs(d.com[i] - d0.com[i]));
    }
    drift.momentum = std::max(drift.momentum, mom);
    drift.com = std::max(drift.com, com);
    drift.energy = std::max(drift.energy, std::abs(d.e_total - d0.e_total));
    drift.ke_max = std::max(drift.ke_max, d.e_kinetic);
    const double ixx = d.inertia[0], iyy = d.inertia[4], ixy = d.inertia[1];
    drift.symmetry = std::max(drift.symmetry, (std::abs(ixx - iyy) + std::abs(ixy)) / (ixx + iyy));
  }
  return drift;
}

}  // namespace

TEST_CASE("inviscid and viscous runs conserve momentum and energy", "[conservation]") {
  for (bool viscous : {false, true})
    for (EnergyForm form : {EnergyForm::Symmetric, EnergyForm::Asymmetric}) {
      auto params = paper_params(3, 0.9, 0.6);
      if (!viscous) params.shear_viscosity = params.bulk_viscosity = params.conductivity = 0.0;
      params.energy_form = form;
      auto sim = paper_lattice(params, 12);
      const Drift d = run_steps(*sim, 300);
      CAPTURE(viscous, form == EnergyForm::Symmetric);
      CHECK(d.ke_max > 0.1);                // the square really moves
      CHECK(d.momentum < 1e-11);            // sum m v at round-off
      CHECK(d.com < 1e-11);
      CHECK(d.energy < 1e-3 * d.ke_max);    // 2nd-order integrator error over 300 steps
      CHECK(d.symmetry < 1e-9);             // the square's D4 symmetry is kept
    }
}

TEST_CASE("energy error falls as dt^2", "[conservation]") {
  double err[2];
  for (int i = 0; i < 2; ++i) {
    auto params = paper_params(3, 1.0, 0.0);
    params.shear_viscosity = params.bulk_viscosity = 0.0;
    params.dt = i == 0 ? 0.02 : 0.01;
    auto sim = paper_lattice(params, 10);
    const double e0 = measure(*sim).e_total;
    for (int s = 0; s < (i == 0 ? 100 : 200); ++s) sim->step();
    err[i] = std::abs(measure(*sim).e_total - e0);
  }
  CHECK(err[0] / err[1] > 3.0);  // second order: ~4
}

TEST_CASE("midpoint integrator conserves momentum and energy too", "[conservation]") {
  auto params = paper_params(3, 0.9, 0.6);
  params.integrator = Integrator::Midpoint;
  auto sim = paper_lattice(params, 10);
  const Drift d = run_steps(*sim, 200);
  CHECK(d.momentum < 1e-11);
  CHECK(d.energy < 1e-3 * d.ke_max);
}

TEST_CASE("relabelling the particles gives the same motion", "[conservation]") {
  auto params = paper_params(3, 0.9, 0.6);
  Particles<2> lattice = make_lattice<2>(lattice_options(12, 12));
  std::vector<std::size_t> perm(lattice.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  std::shuffle(perm.begin(), perm.end(), std::mt19937(42));
  Particles<2> shuffled = lattice;
  for (std::size_t i = 0; i < perm.size(); ++i) {
    shuffled.x[i] = lattice.x[perm[i]];
    shuffled.id[i] = lattice.id[perm[i]];
  }
  Simulation<2> a(params, lattice), b(params, shuffled);
  a.set_uniform_temperature(0.2);
  b.set_uniform_temperature(0.2);
  for (int s = 0; s < 100; ++s) {
    a.step();
    b.step();
  }
  for (std::size_t i = 0; i < perm.size(); ++i) {
    const std::size_t j = perm[i];
    REQUIRE(b.particles().id[i] == a.particles().id[j]);
    CHECK((b.particles().x[i] - a.particles().x[j]).norm() < 1e-10);
    CHECK(b.particles().U[i] == Approx(a.particles().U[j]).epsilon(1e-10));
  }
}

TEST_CASE("a 3-D cubic lattice pulls itself together and conserves", "[conservation][3d]") {
  auto params = paper_params(3, 0.9, 0.6);
  van_der_waals(params).dof = 3;
  // spacing 0.85: a cubic lattice of spacing 0.75 has 1/0.75^3 = 2.37 > 1/b particles per
  // unit volume, beyond the van der Waals limit
  params.h0 = 3 * 0.85;
  auto in = lattice_options(6, 6, 6);
  in.spacing = 0.85;
  auto sim = std::make_unique<Simulation<3>>(params, make_lattice<3>(in));
  sim->set_uniform_temperature(0.2);
  const auto& p = sim->particles();
  CHECK(*std::max_element(p.rho.begin(), p.rho.end()) == Approx(1 / (0.85 * 0.85 * 0.85)).epsilon(0.15));
  const double r0 = measure(*sim).radius;
  const Drift d = run_steps(*sim, 200);
  CHECK(d.ke_max > 0.01);
  CHECK(d.momentum < 1e-11);
  CHECK(d.energy < 1e-2 * d.ke_max);
  CHECK(measure(*sim).radius < r0);  // cohesion contracts the cube
  // the energy error is the integrator's: halving dt cuts it by at least 4 (2nd order)
  params.dt *= 0.5;
  auto fine = std::make_unique<Simulation<3>>(params, make_lattice<3>(in));
  fine->set_uniform_temperature(0.2);
  CHECK(run_steps(*fine, 400).energy < 0.25 * d.energy);
}

TEST_CASE("a blow-up stops with the particle, step and reason", "[failure]") {
  auto params = paper_params(3, 1.0, 0.0);
  params.dt = 2.0;  // far above every stability limit
  auto sim = paper_lattice(params, 10);
  bool failed = false;
  try {
    for (int s = 0; s < 50; ++s) sim->step();
  } catch (const NumericalFailure& e) {
    failed = true;
    CHECK(e.step >= 1);
    CHECK(e.particle_id >= 0);
    CHECK_FALSE(e.reason.empty());
    CHECK(std::string(e.what()).find("step") != std::string::npos);
  }
  CHECK(failed);
}

TEST_CASE("the health check names the first particle with each kind of problem",
          "[failure]") {
  auto sim = paper_lattice(paper_params(3, 0.9, 0.6), 10);
  sim->step();
  REQUIRE_FALSE(sim->check_health());
  static constexpr double inf = std::numeric_limits<double>::infinity();
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* what;
    void (*spoil)(Particles<2>&, std::size_t);
  };
  const Case cases[] = {
      {"not finite", [](Particles<2>& p, std::size_t a) { p.x[a][1] = inf; }},
      {"not finite", [](Particles<2>& p, std::size_t a) { p.v[a][0] = nan; }},
      {"not finite", [](Particles<2>& p, std::size_t a) { p.U[a] = -inf; }},
      {"temperature became negative", [](Particles<2>& p, std::size_t a) { p.T[a] = -1e-9; }},
      {"temperature became negative", [](Particles<2>& p, std::size_t a) { p.T[a] = nan; }},
      {"reached the limit", [](Particles<2>& p, std::size_t a) { p.rho[a] = 2.0; }},
      {"smoothing length collapsed", [](Particles<2>& p, std::size_t a) { p.h[a] = 0.0; }},
  };
  const Particles<2> clean = sim->particles();
  for (const Case& c : cases) {
    for (const std::size_t a : {std::size_t{0}, std::size_t{37}, std::size_t{99}}) {
      sim->mutable_particles() = clean;
      c.spoil(sim->mutable_particles(), a);
      if (a < 99) c.spoil(sim->mutable_particles(), 99);  // a later one is not reported
      const auto failure = sim->check_health();
      INFO(c.what << ", particle " << a);
      REQUIRE(failure);
      CHECK(failure->particle_id == clean.id[a]);
      CHECK(failure->reason.find(c.what) != std::string::npos);
    }
  }
  sim->mutable_particles() = clean;
  CHECK_FALSE(sim->check_health());
}

TEST_CASE("every kernel conserves momentum and energy and keeps the square's symmetry",
          "[conservation][kernel]") {
  for (const std::string& kernel : kernel_names()) {
    auto params = paper_params(3, 0.9, 0.6);
    params.kernel = kernel;
    auto sim = paper_lattice(params, 12);
    const Drift d = run_steps(*sim, 200);
    CAPTURE(kernel);
    CHECK(d.ke_max > 0.1);
    CHECK(d.momentum < 1e-11);
    CHECK(d.energy < 1e-3 * d.ke_max);
    CHECK(d.symmetry < 1e-9);
  }
}
