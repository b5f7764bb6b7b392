// Forces against the gradient of the energy they should derive from, by central finite
// differences on a jittered patch: the cohesive force against -grad(-a sum m rho_bar).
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
