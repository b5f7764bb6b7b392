// Pair terms against independent results: the cohesive force is minus the gradient of the
// cohesive energy (finite difference), the pressure force pushes apart, heat conduction matches
// the analytic Laplacian of a 1-D temperature profile.
#include "core/diagnostics.h"
#include "lattice_fixture.h"

#include <catch2/catch.hpp>

using namespace sphdrop;
using namespace sphdrop::testing;

namespace {

template <int D>
Particles<D> cluster(const std::vector<std::array<double, 3>>& pos) {
  Particles<D> p;
  p.resize(pos.size());
  for (std::size_t a = 0; a < pos.size(); ++a) {
    for (int d = 0; d < D; ++d) p.x[a][d] = pos[a][d];
    p.m[a] = 1.0 + 0.25 * a;
    p.id[a] = static_cast<long long>(a);
  }
  return p;
}

template <int D>
double cohesive_energy(const PhysicsParams& params, Particles<D> p) {
  Simulation<D> sim(params, std::move(p));
  sim.set_uniform_temperature(0.0);
  return measure(sim).e_cohesive;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("cohesive force is minus the gradient of -a sum m rho_bar", "[pair]",
                       ((int D), D), 2, 3) {
  PhysicsParams params = default_physics_params();
  params.h0 = 1.5;
  params.shear_viscosity = params.bulk_viscosity = params.conductivity = 0.0;
  const std::vector<std::array<double, 3>> pos = {
      {0.0, 0.0, 0.0}, {0.9, 0.3, 0.2}, {-0.4, 1.1, -0.3}, {1.7, -0.8, 0.4}};
  Simulation<D> sim(params, cluster<D>(pos));
  sim.set_uniform_temperature(0.0);  // T = 0: no repulsive pressure, cohesion alone
  const auto& acc = sim.particles().acc;
  const double eps = 1e-6;
  for (std::size_t a = 0; a < pos.size(); ++a)
    for (int d = 0; d < D; ++d) {
      auto plus = cluster<D>(pos), minus = cluster<D>(pos);
      plus.x[a][d] += eps;
      minus.x[a][d] -= eps;
      const double grad = (cohesive_energy(params, plus) - cohesive_energy(params, minus)) / (2 * eps);
      const double m = sim.particles().m[a];
      CAPTURE(a, d);
      CHECK(m * acc[a][d] == Approx(-grad).epsilon(1e-6).margin(1e-9));
    }
  // the force is attractive: particle 1 is pulled towards particle 0's side
  CHECK(acc[1][0] < 0.0);
}

TEST_CASE("repulsive pressure pushes a pair apart, cohesion pulls it together", "[pair]") {
  PhysicsParams params = default_physics_params();
  params.h0 = 1.5;
  params.shear_viscosity = params.bulk_viscosity = params.conductivity = 0.0;
  {
    van_der_waals(params).a = 1e-12;  // pressure alone
    Simulation<2> sim(params, cluster<2>({{0, 0, 0}, {1.0, 0, 0}}));
    sim.set_uniform_temperature(1.0);
    CHECK(sim.particles().acc[0][0] < 0.0);
    CHECK(sim.particles().acc[1][0] > 0.0);
    // momentum: m0 a0 + m1 a1 = 0
    const auto& p = sim.particles();
    CHECK(p.m[0] * p.acc[0][0] + p.m[1] * p.acc[1][0] == Approx(0.0).margin(1e-12));
  }
}

TEST_CASE("heat conduction matches the Laplacian of a 1-D profile", "[pair][heat]") {
  // T = T0 + alpha x^2 on a lattice at rest: dU/dt = kappa T''/rho = 2 kappa alpha / rho in the
  // interior. No cohesion (a -> 0) and v = 0, so conduction is the only rate.
  PhysicsParams params = default_physics_params();
  van_der_waals(params).a = 1e-12;
  params.h0 = 3.0 * 0.75;
  params.shear_viscosity = params.bulk_viscosity = 0.0;
  params.conductivity = 5.0;
  Simulation<2> sim(params, make_lattice<2>(lattice_options(40, 40)));
  const double alpha = 1e-3;
  std::vector<double> T(sim.particles().size());
  for (std::size_t a = 0; a < T.size(); ++a) T[a] = 0.5 + alpha * sim.particles().x[a][0] * sim.particles().x[a][0];
  sim.set_temperatures(T);
  const auto& p = sim.particles();
  int checked = 0;
  for (std::size_t a = 0; a < p.size(); ++a) {
    if (p.x[a].cwiseAbs().maxCoeff() > 8.0) continue;  // interior: two kernel radii from the edge
    const double expected = 2.0 * params.conductivity * alpha / p.rho[a];
    CHECK(p.dUdt[a] == Approx(expected).epsilon(0.03));
    ++checked;
  }
  CHECK(checked > 100);
  // heat is conserved exactly: sum m dU/dt = 0 over all particles
  double total = 0, scale = 0;
  for (std::size_t a = 0; a < p.size(); ++a) {
    total += p.m[a] * p.dUdt[a];
    scale += std::abs(p.m[a] * p.dUdt[a]);
  }
  CHECK(std::abs(total) < 1e-12 * scale);
}

TEST_CASE("viscous stress of a uniform shear flow", "[pair][viscosity]") {
  // v = (gamma y, 0): the velocity gradient estimate in the interior is dv_x/dy = gamma, and
  // the asymmetric energy form's heating is S:G/rho = eta gamma^2 / rho (no divergence).
  PhysicsParams params = default_physics_params();
  van_der_waals(params).a = 1e-12;
  van_der_waals(params).k_B = 1e-12;  // negligible pressure
  params.h0 = 2.25;
  params.shear_viscosity = 1.0;
  params.conductivity = 0.0;
  params.energy_form = EnergyForm::Asymmetric;
  Simulation<2> sim(params, make_lattice<2>(lattice_options(30, 30)));
  const double gamma = 0.01;
  for (std::size_t a = 0; a < sim.particles().size(); ++a)
    sim.mutable_particles().v[a] = Eigen::Vector2d(gamma * sim.particles().x[a][1], 0.0);
  sim.set_uniform_temperature(0.5);
  const auto& p = sim.particles();
  for (std::size_t a = 0; a < p.size(); ++a) {
    if (p.x[a].cwiseAbs().maxCoeff() > 6.0) continue;
    CHECK(p.grad_v[a](0, 1) == Approx(gamma).epsilon(0.02));
    CHECK(std::abs(p.grad_v[a](0, 0)) < 1e-3 * gamma);
    CHECK(p.dUdt[a] == Approx(params.shear_viscosity * gamma * gamma / p.rho[a]).epsilon(0.04));
  }
}
