// Forces against the gradient of the energy they should derive from, by central finite
// differences on a jittered patch: the cohesive force against -grad(-a sum m rho_bar), the
// pressure and cohesive forces against -grad of the energy at fixed entropies; the energy
// rates against the power of the forces, and the cohesive work against -a d rho_bar/dt.
#include "core/diagnostics.h"
#include "lattice_fixture.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace sphdrop;
using namespace sphdrop::testing;

namespace {

/// n^D lattice of spacing 0.75 with every coordinate moved by up to +-0.15 (fixed seed).
template <int D>
Particles<D> jittered_patch(int n) {
  Particles<D> p = make_lattice<D>(D == 2 ? lattice_options(n, n) : lattice_options(n, n, n));
  std::mt19937 rng(7);
  for (auto& x : p.x)
    for (int d = 0; d < D; ++d) x[d] += 0.15 * (2.0 * (rng() / 4294967296.0) - 1.0);
  return p;
}

template <int D>
double cohesive_energy(const PhysicsParams& params, Particles<D> p) {
  Simulation<D> sim(params, std::move(p));
  sim.set_uniform_temperature(0.0);
  return measure(sim).e_cohesive;
}

/// rms over the checked components of (m a + dPhi/dx), over the rms of m a; T = 0 so that
/// cohesion is the only force.
template <int D>
double cohesive_force_error(const PhysicsParams& params, int n, std::size_t every) {
  const Particles<D> start = jittered_patch<D>(n);
  Simulation<D> sim(params, start);
  sim.set_uniform_temperature(0.0);
  const auto& p = sim.particles();
  const double eps = 1e-5;
  double err2 = 0, norm2 = 0;
  for (std::size_t a = 0; a < p.size(); a += every)
    for (int d = 0; d < D; ++d) {
      Particles<D> plus = start, minus = start;
      plus.x[a][d] += eps;
      minus.x[a][d] -= eps;
      const double grad =
          (cohesive_energy(params, plus) - cohesive_energy(params, minus)) / (2 * eps);
      const double force = p.m[a] * p.acc[a][d];
      err2 += (force + grad) * (force + grad);
      norm2 += force * force;
    }
  return std::sqrt(err2 / norm2);
}

/// Random velocities of size ~0.3 (fixed seed).
template <int D>
void stir(Particles<D>& p) {
  std::mt19937 rng(11);
  for (auto& v : p.v)
    for (int d = 0; d < D; ++d) v[d] = 0.3 * (2.0 * (rng() / 4294967296.0) - 1.0);
}

PhysicsParams cohesion_only(double k, double eps) {
  auto params = paper_params(3, k, eps);
  params.shear_viscosity = params.bulk_viscosity = params.conductivity = 0.0;
  van_der_waals(params).b = 0.2;  // room for the jittered (and the 3-D) densities; T = 0 anyway
  return params;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("cohesive force is -grad(-a sum m rho_bar) with a fixed kernel", "[pair]",
                       ((int D), D), 2, 3) {
  const double err = cohesive_force_error<D>(cohesion_only(1.0, 0.0), D == 2 ? 12 : 6, D == 2 ? 1 : 5);
  CHECK(err < 1e-6);
}

TEMPLATE_TEST_CASE_SIG("with ADKE the paper's cohesive force is not the energy's gradient",
                       "[pair][adke]", ((int D), D), 2, 3) {
  // eps = 0.6, k = 0.9: h_a depends on the positions through the pilot density, and the
  // paper's force keeps no dh/dx term; the gap is of order 10 %
  const double err = cohesive_force_error<D>(cohesion_only(0.9, 0.6), D == 2 ? 12 : 6, D == 2 ? 1 : 5);
  CAPTURE(err);
  CHECK(err > 0.03);
  CHECK(err < 0.5);
}

TEMPLATE_TEST_CASE_SIG("with a fixed cohesion length the cohesive force is the energy's gradient "
                       "under ADKE too", "[pair][adke][cohesion_length]", ((int D), D), 2, 3) {
  auto params = cohesion_only(0.9, 0.6);
  params.cohesion_length = 4.5;
  const double err = cohesive_force_error<D>(params, D == 2 ? 12 : 6, D == 2 ? 1 : 5);
  CHECK(err < 1e-6);
}

TEST_CASE("a fixed cohesion length does not follow h", "[cohesion_length]") {
  // rho_bar depends only on the positions and H: changing the kernel dilation (h) leaves it
  auto narrow = paper_params(3, 1.0, 0.0), wide = paper_params(4, 1.0, 0.0);
  narrow.cohesion_length = wide.cohesion_length = 4.5;
  auto a = paper_lattice(narrow), b = paper_lattice(wide);
  CHECK(a->particles().h[kCentre] != b->particles().h[kCentre]);
  for (std::size_t i = 0; i < a->particles().size(); ++i)
    REQUIRE(a->particles().rho_bar[i] == Approx(b->particles().rho_bar[i]).epsilon(1e-12));
  // and equals the relative range at the same H: c h = 2 * 2.25 = 4.5 (V3)
  CHECK(a->particles().rho_bar[kCentre] == Approx(1.77794).epsilon(1e-5));
  CHECK(a->particles().rho_bar[kCorner] == Approx(0.65280).epsilon(1e-5));
  // a cohesive range shorter than h: the SPH density still sees every pair within h
  auto short_range = paper_params(4, 1.0, 0.0);
  short_range.cohesion_length = 1.0;
  auto c = paper_lattice(short_range);
  auto d = paper_lattice(paper_params(4, 1.0, 0.0));
  for (std::size_t i = 0; i < c->particles().size(); ++i)
    REQUIRE(c->particles().rho[i] == Approx(d->particles().rho[i]).epsilon(1e-12));
}

TEMPLATE_TEST_CASE_SIG("with grad_h the ADKE cohesive force is -grad(-a sum m rho_bar)",
                       "[pair][adke][grad_h]", ((int D), D), 2, 3) {
  for (bool inverted : {false, true}) {
    auto params = cohesion_only(0.9, 0.6);
    params.adke_grad_h = true;
    params.adke_inverted = inverted;
    const double err = cohesive_force_error<D>(params, D == 2 ? 12 : 6, D == 2 ? 1 : 5);
    CAPTURE(inverted, err);
    CHECK(err < 1e-6);
  }
}

namespace {

/// The energy of `p` when every particle keeps the entropy it has in `reference`: on the vdW
/// adiabat T (1/rho - b)^(k/c_v) = const, so T_a = T_ref (1/rho_ref - b)/(1/rho - b))^(k/c_v).
template <int D>
double energy_at_fixed_entropy(const PhysicsParams& params, const Particles<D>& reference,
                               Particles<D> p) {
  const VanDerWaals& eos = van_der_waals(params);
  Simulation<D> sim(params, std::move(p));
  sim.set_uniform_temperature(0.0);  // densities at the new positions
  const auto& q = sim.particles();
  const double exponent = eos.k_B / eos.heat_capacity();
  double e = 0;
  for (std::size_t a = 0; a < q.size(); ++a) {
    const double T = reference.T[a] * std::pow((1.0 / reference.rho[a] - eos.b) /
                                                   (1.0 / q.rho[a] - eos.b), exponent);
    e += q.m[a] * (eos.internal_energy(T, q.rho_bar[a]) + 0.5 * q.v[a].squaredNorm());
  }
  return e;
}

/// rms of (m a + dE/dx) over rms of m a, E at fixed entropies, inviscid and non-conducting.
template <int D>
double total_force_error(const PhysicsParams& params, int n, std::size_t every) {
  const Particles<D> start = jittered_patch<D>(n);
  Simulation<D> sim(params, start);
  sim.set_uniform_temperature(0.3);
  const Particles<D> reference = sim.particles();
  const double eps = 1e-5;
  double err2 = 0, norm2 = 0;
  for (std::size_t a = 0; a < start.size(); a += every)
    for (int d = 0; d < D; ++d) {
      Particles<D> plus = start, minus = start;
      plus.x[a][d] += eps;
      minus.x[a][d] -= eps;
      const double grad = (energy_at_fixed_entropy(params, reference, plus) -
                           energy_at_fixed_entropy(params, reference, minus)) /
                          (2 * eps);
      const double force = reference.m[a] * reference.acc[a][d];
      err2 += (force + grad) * (force + grad);
      norm2 += force * force;
    }
  return std::sqrt(err2 / norm2);
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("with grad_h pressure and cohesion are -grad of the energy at fixed "
                       "entropy", "[pair][adke][grad_h]", ((int D), D), 2, 3) {
  auto params = cohesion_only(0.9, 0.6);
  const double err_paper = total_force_error<D>(params, D == 2 ? 10 : 5, D == 2 ? 1 : 4);
  params.adke_grad_h = true;
  const double err = total_force_error<D>(params, D == 2 ? 10 : 5, D == 2 ? 1 : 4);
  CAPTURE(err_paper, err);
  CHECK(err < 1e-6);
  CHECK(err_paper > 0.01);
  // a fixed kernel needs no correction
  const double err_fixed = total_force_error<D>(cohesion_only(1.0, 0.0), D == 2 ? 10 : 5, D == 2 ? 1 : 4);
  CHECK(err_fixed < 1e-6);
}

TEST_CASE("the energy rates balance the forces' power exactly", "[pair][conservation]") {
  // sum_a m_a (v_a . dv_a/dt + dU_a/dt) = dE/dt = 0 of the semi-discrete equations, with and
  // without grad_h, inviscid or viscous, both work forms
  for (bool grad_h : {false, true})
    for (bool viscous : {false, true})
      for (EnergyForm form : {EnergyForm::Symmetric, EnergyForm::Asymmetric}) {
        auto params = paper_params(3, 0.9, 0.6);
        van_der_waals(params).b = 0.2;
        params.adke_grad_h = grad_h;
        params.energy_form = form;
        if (!viscous) params.shear_viscosity = params.bulk_viscosity = params.conductivity = 0;
        Particles<2> p = jittered_patch<2>(12);
        stir(p);
        Simulation<2> sim(params, p);
        std::vector<double> T(p.size());
        for (std::size_t a = 0; a < T.size(); ++a) T[a] = 0.2 + 0.1 * std::sin(0.7 * a);
        sim.set_temperatures(T);
        const auto& q = sim.particles();
        double power = 0, scale = 0;
        for (std::size_t a = 0; a < q.size(); ++a) {
          const double kinetic = q.m[a] * q.v[a].dot(q.acc[a]), internal = q.m[a] * q.dUdt[a];
          power += kinetic + internal;
          scale += std::abs(kinetic) + std::abs(internal);
        }
        CAPTURE(grad_h, viscous, form == EnergyForm::Symmetric);
        CHECK(std::abs(power) < 1e-13 * scale);
      }
}

TEST_CASE("with grad_h cohesion moves no heat: dU/dt = -a d rho_bar/dt per particle",
          "[pair][adke][grad_h]") {
  // T = 0 and no viscosity: dU_a/dt is the cohesive work alone; d rho_bar_a/dt by a central
  // difference along the velocities
  auto max_relative_gap = [](bool grad_h) {
    auto params = cohesion_only(0.9, 0.6);
    params.adke_grad_h = grad_h;
    Particles<2> p = jittered_patch<2>(12);
    stir(p);
    Simulation<2> sim(params, p);
    sim.set_uniform_temperature(0.0);
    const double dt = 1e-5;
    auto rho_bar_after = [&](double t) {
      Particles<2> moved = p;
      for (std::size_t a = 0; a < p.size(); ++a) moved.x[a] += t * p.v[a];
      Simulation<2> s(params, moved);
      s.set_uniform_temperature(0.0);
      return s.particles().rho_bar;
    };
    const auto plus = rho_bar_after(dt), minus = rho_bar_after(-dt);
    double gap = 0, scale = 0;
    for (std::size_t a = 0; a < p.size(); ++a) {
      const double expected = -van_der_waals(params).a * (plus[a] - minus[a]) / (2 * dt);
      gap = std::max(gap, std::abs(sim.particles().dUdt[a] - expected));
      scale = std::max(scale, std::abs(expected));
    }
    return gap / scale;
  };
  const double paper = max_relative_gap(false), consistent = max_relative_gap(true);
  CAPTURE(paper, consistent);
  CHECK(consistent < 1e-6);
  CHECK(paper > 0.01);  // the paper's scheme heats or cools by the dh/dt part of rho_bar
}

TEST_CASE("grad_h runs conserve momentum and energy to the integrator's error",
          "[conservation][grad_h]") {
  for (bool viscous : {false, true}) {
    auto params = paper_params(3, 0.9, 0.6);
    params.adke_grad_h = true;
    params.energy_form = EnergyForm::Asymmetric;
    if (!viscous) params.shear_viscosity = params.bulk_viscosity = params.conductivity = 0;
    auto sim = paper_lattice(params, 12);
    const double e0 = measure(*sim).e_total;
    double ke_max = 0, de = 0, mom = 0;
    for (int s = 0; s < 300; ++s) {
      sim->step();
      const Diagnostics d = measure(*sim);
      ke_max = std::max(ke_max, d.e_kinetic);
      de = std::max(de, std::abs(d.e_total - e0));
      mom = std::max({mom, std::abs(d.momentum[0]), std::abs(d.momentum[1])});
    }
    CAPTURE(viscous);
    CHECK(ke_max > 0.1);
    CHECK(mom < 1e-11);
    CHECK(de < 1e-3 * ke_max);
  }
}
