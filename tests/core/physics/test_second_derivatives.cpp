// Viscosity and heat conduction, two-pass (the paper) and one-pass (Espanol & Revenga 2003,
// Cleary & Monaghan 1999): smooth waves against their analytic rates, the particle-to-particle
// alternation that only one pass sees, exact conservation per pair, non-negative heating.
#include "core/config/run_config.h"
#include "core/diagnostics.h"
#include "core/kernels/lucy.h"
#include "core/physics/pair_viscosity.h"
#include "lattice_fixture.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace sphdrop;
using namespace sphdrop::testing;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Fluid with negligible cohesion and pressure (a, k_B -> 0 would make T meaningless: keep
/// k_B and let the interior's pressure gradient vanish by symmetry of the lattice).
PhysicsParams transport_only(SecondDerivatives second, double eta, double zeta, double kappa) {
  PhysicsParams params = paper_params(3.0, 1.0, 0.0);
  van_der_waals(params).a = 1e-12;
  params.second_derivatives = second;
  params.shear_viscosity = eta;
  params.bulk_viscosity = zeta;
  params.conductivity = kappa;
  return params;
}

/// Least-squares amplitude of f against sin(k q) over the particles `use` selects.
template <class F, class Q, class Use>
double amplitude(std::size_t n, F f, Q q, double k, Use use) {
  double num = 0, den = 0;
  for (std::size_t a = 0; a < n; ++a) {
    if (!use(a)) continue;
    const double s = std::sin(k * q(a));
    num += f(a) * s;
    den += s * s;
  }
  return num / den;
}

/// An nx x ny lattice's particles more than two kernel radii from its edges.
auto interior_of(const Particles<2>& p, int nx, int ny, double margin = 4.5) {
  const double X = 0.5 * (nx - 1) * 0.75 - margin, Y = 0.5 * (ny - 1) * 0.75 - margin;
  return [&p, X, Y](std::size_t a) {
    return std::abs(p.x[a][0]) < X && std::abs(p.x[a][1]) < Y;
  };
}

}  // namespace

TEST_CASE("a smooth temperature wave decays at kappa k^2 / rho (both forms)", "[heat]") {
  const int nx = 80, ny = 20;
  const double lambda = 30.0, k = 2 * kPi / lambda, dT = 0.01, kappa = 5.0;
  for (SecondDerivatives form : {SecondDerivatives::TwoPass, SecondDerivatives::OnePass}) {
    Simulation<2> sim(transport_only(form, 0, 0, kappa), make_lattice<2>(lattice_options(nx, ny)));
    std::vector<double> T(sim.particles().size());
    for (std::size_t a = 0; a < T.size(); ++a) T[a] = 0.3 + dT * std::sin(k * sim.particles().x[a][0]);
    sim.set_temperatures(T);
    const auto& p = sim.particles();
    const auto inside = interior_of(p, nx, ny);
    const double rate = amplitude(
        p.size(), [&](std::size_t a) { return p.dUdt[a] * p.rho[a]; },
        [&](std::size_t a) { return p.x[a][0]; }, k, inside);
    CAPTURE(form == SecondDerivatives::OnePass);
    CHECK(rate == Approx(-kappa * k * k * dT).epsilon(0.05));
    double total = 0, scale = 0;  // heat is conserved exactly
    for (std::size_t a = 0; a < p.size(); ++a) {
      total += p.m[a] * p.dUdt[a];
      scale += std::abs(p.m[a] * p.dUdt[a]);
    }
    CHECK(std::abs(total) < 1e-13 * scale);
  }
}

TEST_CASE("a temperature checkerboard decays in one pass; two passes do not see it", "[heat]") {
  const int n = 30;
  double rate[2];
  for (int i = 0; i < 2; ++i) {
    const auto form = i ? SecondDerivatives::OnePass : SecondDerivatives::TwoPass;
    Simulation<2> sim(transport_only(form, 0, 0, 5.0), make_lattice<2>(lattice_options(n, n)));
    std::vector<double> T(sim.particles().size());
    for (std::size_t a = 0; a < T.size(); ++a) T[a] = 0.3 + 0.01 * (((a % n) + (a / n)) % 2 ? 1 : -1);
    sim.set_temperatures(T);
    const auto& p = sim.particles();
    const auto inside = interior_of(p, n, n);
    double sum = 0;
    int count = 0;
    for (std::size_t a = 0; a < p.size(); ++a) {
      if (!inside(a)) continue;
      const double deviation = T[a] - 0.3;
      if (i) CHECK(p.dUdt[a] * deviation < 0);  // every interior particle relaxes
      sum += p.dUdt[a] / deviation;
      ++count;
    }
    rate[i] = sum / count;
  }
  CAPTURE(rate[0], rate[1]);
  CHECK(rate[1] < -1.0);                      // decays within a few time units
  CHECK(std::abs(rate[0]) < 1e-9 * std::abs(rate[1]));  // the two-pass null space
}

TEST_CASE("velocity waves are damped at the Newtonian rates (both forms)", "[viscosity]") {
  const double lambda = 30.0, k = 2 * kPi / lambda, dv = 0.01, eta = 1.0, zeta = 0.4;
  for (SecondDerivatives form : {SecondDerivatives::TwoPass, SecondDerivatives::OnePass})
    for (bool shear : {true, false}) {
      // shear: v_x = dv sin(k y), rate eta k^2 / rho; compression: v_x = dv sin(k x), rate
      // (zeta + (2 - 2/d) eta) k^2 / rho
      const int nx = shear ? 20 : 80, ny = shear ? 80 : 20;
      auto acceleration = [&](double eta_, double zeta_) {
        Simulation<2> sim(transport_only(form, eta_, zeta_, 0),
                          make_lattice<2>(lattice_options(nx, ny)));
        auto& p = sim.mutable_particles();
        for (std::size_t a = 0; a < p.size(); ++a)
          p.v[a] = Eigen::Vector2d(dv * std::sin(k * p.x[a][shear ? 1 : 0]), 0.0);
        sim.set_uniform_temperature(0.3);
        return sim.particles();
      };
      const Particles<2> with = acceleration(eta, zeta), without = acceleration(0, 0);
      const auto inside = interior_of(with, nx, ny);
      const double rate = amplitude(
          with.size(),
          [&](std::size_t a) { return (with.acc[a][0] - without.acc[a][0]) * with.rho[a]; },
          [&](std::size_t a) { return with.x[a][shear ? 1 : 0]; }, k, inside);
      const double mu = shear ? eta : zeta + eta;
      CAPTURE(form == SecondDerivatives::OnePass, shear);
      CHECK(rate == Approx(-mu * k * k * dv).epsilon(0.05));
    }
}

TEST_CASE("one-pass viscosity heats a uniform shear at eta gamma^2 / rho, and no particle "
          "cools", "[viscosity]") {
  const double gamma = 0.01, eta = 1.0;
  Simulation<2> sim(transport_only(SecondDerivatives::OnePass, eta, 0.1, 0),
                    make_lattice<2>(lattice_options(30, 30)));
  for (std::size_t a = 0; a < sim.particles().size(); ++a)
    sim.mutable_particles().v[a] = Eigen::Vector2d(gamma * sim.particles().x[a][1], 0.0);
  sim.set_uniform_temperature(0.5);
  Simulation<2> still(transport_only(SecondDerivatives::OnePass, 0, 0, 0),
                      make_lattice<2>(lattice_options(30, 30)));
  still.mutable_particles().v = sim.particles().v;
  still.set_uniform_temperature(0.5);
  const auto& p = sim.particles();
  const auto inside = interior_of(p, 30, 30);
  for (std::size_t a = 0; a < p.size(); ++a) {
    const double heating = p.dUdt[a] - still.particles().dUdt[a];
    CHECK(heating >= -1e-15);
    if (inside(a)) {
      CHECK(heating == Approx(eta * gamma * gamma / p.rho[a]).epsilon(0.04));
      CHECK(std::abs(p.acc[a][0] - still.particles().acc[a][0]) < 1e-3 * gamma);  // lap v = 0
    }
  }
}

TEST_CASE("one-pass viscosity heats a pure strain at eta |grad v|^2 / rho: half the Newtonian "
          "2 eta e:e (why it under-damps a drop's capillary mode)", "[viscosity]") {
  // v = eps (x, -y): irrotational, divergence-free, the flow of a 2-D drop's n = 2 mode. The
  // Newtonian dissipation is 2 eta e:e = 4 eta eps^2; the pair force dissipates
  // eta d_i v_j d_i v_j = 2 eta eps^2 (docs/validation.md, study 2). Two passes heat by the
  // per-particle stress, S : grad v = 2 eta e:e.
  const double eps = 0.01, eta = 1.0;
  for (SecondDerivatives form : {SecondDerivatives::OnePass, SecondDerivatives::TwoPass}) {
    auto heated = [&](double eta_) {
      Simulation<2> sim(transport_only(form, eta_, 0.0, 0), make_lattice<2>(lattice_options(30, 30)));
      for (std::size_t a = 0; a < sim.particles().size(); ++a) {
        const auto& x = sim.particles().x[a];
        sim.mutable_particles().v[a] = Eigen::Vector2d(eps * x[0], -eps * x[1]);
      }
      sim.set_uniform_temperature(0.5);
      return sim.particles();
    };
    const Particles<2> with = heated(eta), without = heated(0.0);
    const auto inside = interior_of(with, 30, 30);
    const double expected = (form == SecondDerivatives::OnePass ? 2.0 : 4.0) * eta * eps * eps;
    CAPTURE(form == SecondDerivatives::OnePass);
    for (std::size_t a = 0; a < with.size(); ++a)
      if (inside(a))
        CHECK((with.dUdt[a] - without.dUdt[a]) * with.rho[a] == Approx(expected).epsilon(0.04));
  }
}

TEST_CASE("one-pass viscosity damps a velocity checkerboard that two passes do not see",
          "[viscosity]") {
  const int n = 30;
  double power[2];
  for (int i = 0; i < 2; ++i) {
    const auto form = i ? SecondDerivatives::OnePass : SecondDerivatives::TwoPass;
    auto kinetic_power = [&](double eta) {
      Simulation<2> sim(transport_only(form, eta, 0.0, 0), make_lattice<2>(lattice_options(n, n)));
      auto& p = sim.mutable_particles();
      for (std::size_t a = 0; a < p.size(); ++a)
        p.v[a] = Eigen::Vector2d(((a % n) + (a / n)) % 2 ? 0.01 : -0.01, 0.0);
      sim.set_uniform_temperature(0.3);
      const auto& q = sim.particles();
      const auto inside = interior_of(q, n, n);
      double w = 0;
      for (std::size_t a = 0; a < q.size(); ++a)
        if (inside(a)) w += q.m[a] * q.v[a].dot(q.acc[a]);
      return w;
    };
    power[i] = kinetic_power(1.0) - kinetic_power(0.0);
  }
  CAPTURE(power[0], power[1]);
  CHECK(power[1] < 0);
  CHECK(std::abs(power[0]) < 1e-9 * std::abs(power[1]));
}

TEST_CASE("one-pass runs conserve energy per pair and momentum exactly", "[conservation]") {
  for (bool grad_h : {false, true})
    for (EnergyForm form : {EnergyForm::Symmetric, EnergyForm::Asymmetric}) {
      auto params = paper_params(3, 0.9, 0.6);
      params.second_derivatives = SecondDerivatives::OnePass;
      params.adke_grad_h = grad_h;
      params.energy_form = form;
      van_der_waals(params).b = 0.2;
      Particles<2> p = make_lattice<2>(lattice_options(12, 12));
      std::mt19937 rng(3);
      for (std::size_t a = 0; a < p.size(); ++a) {
        p.x[a] += Eigen::Vector2d(0.1 * (rng() / 4294967296.0 - 0.5), 0.1 * (rng() / 4294967296.0 - 0.5));
        p.v[a] = Eigen::Vector2d(0.3 * (rng() / 4294967296.0 - 0.5), 0.3 * (rng() / 4294967296.0 - 0.5));
      }
      Simulation<2> sim(params, p);
      std::vector<double> T(p.size());
      for (std::size_t a = 0; a < T.size(); ++a) T[a] = 0.2 + 0.1 * std::cos(1.3 * a);
      sim.set_temperatures(T);
      const auto& q = sim.particles();
      double power = 0, scale = 0;
      Eigen::Vector2d momentum = Eigen::Vector2d::Zero();
      double momentum_scale = 0;
      for (std::size_t a = 0; a < q.size(); ++a) {
        const double kinetic = q.m[a] * q.v[a].dot(q.acc[a]), internal = q.m[a] * q.dUdt[a];
        power += kinetic + internal;
        scale += std::abs(kinetic) + std::abs(internal);
        momentum += q.m[a] * q.acc[a];
        momentum_scale += q.m[a] * q.acc[a].norm();
      }
      CAPTURE(grad_h, form == EnergyForm::Symmetric);
      CHECK(std::abs(power) < 1e-13 * scale);
      CHECK(momentum.norm() < 1e-13 * momentum_scale);
    }
}

TEST_CASE("one_pass is refused where its pair dissipation could be negative", "[config]") {
  config::json j = {{"physics", {{"second_derivatives", "one_pass"}}},
                    {"fluid", {{"shear_viscosity", 0.012}, {"bulk_viscosity", 0.1}}}};
  const auto problems = config::validate(j);
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].pointer == "/physics/second_derivatives");
  j["fluid"]["bulk_viscosity"] = 0.02;
  CHECK(config::validate(j).empty());
}

TEST_CASE("the pair viscosity of two particles of unequal mass", "[conservation]") {
  // one pair, every factor distinct: the force of Espanol & Revenga's eq. 22 written out
  // here, equal and opposite; its power given to the two particles as heat, half each
  using Vec = Eigen::Vector2d;
  const std::vector<Vec> v{Vec(0.3, -0.2), Vec(-0.1, 0.45)};
  const std::vector<double> rho{1.3, 0.7};
  const PairViscosityCoefficients k = PairViscosityCoefficients::of(2, 1.1, 0.2);
  const PairViscosity<2> viscosity{v.data(), rho.data(), k};
  PairSample<2> s;
  s.a = 0;
  s.b = 1;
  s.ma = 0.8;
  s.mb = 1.7;
  s.dx = Vec(0.6, -0.35);
  s.r = s.dx.norm();
  s.F = LucyKernel<2>::gradient_factor(s.r, 1.9);
  REQUIRE(s.F < 0.0);
  Rates<2> a{}, b{};
  viscosity(s, a, b);

  const Vec e = s.dx / s.r, v_ba = v[1] - v[0];
  const Vec force_on_a =
      s.ma * s.mb / (rho[0] * rho[1]) * (-s.F) * (k.A * v_ba + k.B * e.dot(v_ba) * e);
  const Vec acc_a(a.acc[0], a.acc[1]), acc_b(b.acc[0], b.acc[1]);
  CHECK((acc_a - force_on_a / s.ma).norm() < 1e-14 * force_on_a.norm());
  CHECK((acc_b + force_on_a / s.mb).norm() < 1e-14 * force_on_a.norm());
  CHECK((viscosity.force_on_a(s) - force_on_a).norm() < 1e-14 * force_on_a.norm());
  const double power = force_on_a.dot(v_ba);  // Q_ab, taken from the motion
  REQUIRE(power > 0.0);
  CHECK(s.ma * a.dUdt == Approx(0.5 * power).epsilon(1e-14));
  CHECK(s.mb * b.dUdt == Approx(0.5 * power).epsilon(1e-14));
  const double kinetic = s.ma * acc_a.dot(v[0]) + s.mb * acc_b.dot(v[1]);
  CHECK(std::abs(kinetic + s.ma * a.dUdt + s.mb * b.dUdt) < 1e-14 * power);
}
