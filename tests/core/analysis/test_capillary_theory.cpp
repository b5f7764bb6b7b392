// The linear drop theory of capillary_theory.h against independent numerical integrals: the
// capillary frequency from the surface energy of a deformed drop and the kinetic energy of its
// potential flow (omega^2 = stiffness / inertia), the viscous damping rate from the volume
// integral of the dissipation 2 mu e:e of that flow (gamma = <dissipation> / (2 energy)).
#include "core/analysis/capillary_theory.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>

using namespace sphdrop::analysis::theory;

namespace {
constexpr double pi = 3.14159265358979323846;

double integrate(const std::function<double(double)>& f, double a, double b, int n = 4000) {
  double s = 0;  // Simpson
  const double h = (b - a) / n;
  for (int i = 0; i <= n; ++i) s += f(a + i * h) * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
  return s * h / 3;
}

double legendre(int n, double x) {
  return n == 2 ? 0.5 * (3 * x * x - 1) : n == 3 ? 0.5 * (5 * x * x * x - 3 * x) : 1.0;
}

// 2-D drop r(theta) = c R (1 + eps cos n theta), c keeping the area pi R^2: perimeter
double perimeter_2d(int n, double R, double eps) {
  const double area_factor = integrate([&](double t) {
    const double s = 1 + eps * std::cos(n * t);
    return 0.5 * s * s;
  }, 0, 2 * pi);
  const double c = std::sqrt(pi / area_factor);
  return integrate([&](double t) {
    const double r = c * R * (1 + eps * std::cos(n * t));
    const double dr = -c * R * eps * n * std::sin(n * t);
    return std::sqrt(r * r + dr * dr);
  }, 0, 2 * pi);
}

// 3-D drop r(theta) = c R (1 + eps P_n(cos theta)) at fixed volume: surface area
double area_3d(int n, double R, double eps) {
  const double vol_factor = integrate([&](double t) {
    const double s = 1 + eps * legendre(n, std::cos(t));
    return 2 * pi / 3 * s * s * s * std::sin(t);
  }, 0, pi);
  const double c = std::cbrt(4 * pi / 3 / vol_factor);
  const double h = 1e-6;
  return integrate([&](double t) {
    const double r = c * R * (1 + eps * legendre(n, std::cos(t)));
    const double dr = c * R * eps * (legendre(n, std::cos(t + h)) - legendre(n, std::cos(t - h))) / (2 * h);
    return 2 * pi * r * std::sqrt(r * r + dr * dr) * std::sin(t);
  }, 0, pi);
}

// second derivative in eps at 0 of a function even in eps
double stiffness(const std::function<double(double)>& f) {
  const double e = 1e-3;
  return (f(e) - 2 * f(0) + f(-e)) / (e * e);
}

}  // namespace

TEST_CASE("2-D capillary frequency from surface energy and potential-flow inertia",
          "[analysis][theory]") {
  const double sigma = 2.2, rho = 1.83, R = 12.5;
  for (int n : {2, 3, 4}) {
    // surface energy sigma dL = k eps^2 / 2; velocity potential phi = A r^n cos(n theta) with
    // d r / dt = R deps/dt cos(n theta) at the rim: A = R^(2-n) eps' / n, and the kinetic
    // energy (rho/2) int |grad phi|^2 dA = (rho/2) int_0^R n^2 A^2 r^(2n-2) 2 pi r dr
    const double k = sigma * stiffness([&](double e) { return perimeter_2d(n, R, e); });
    const double A = std::pow(R, 2 - n) / n;  // per unit eps'
    // |grad phi|^2 = n^2 A^2 r^(2n-2) does not depend on theta; KE = inertia eps'^2 / 2
    const double inertia = 2 * 0.5 * rho * integrate([&](double r) {
      return n * n * A * A * std::pow(r, 2 * n - 2) * 2 * pi * r;
    }, 0, R);
    CHECK(std::sqrt(k / inertia) == Approx(capillary_frequency(2, n, sigma, rho, R)).epsilon(1e-5));
  }
}

TEST_CASE("3-D capillary frequency (Rayleigh) from the same energy balance", "[analysis][theory]") {
  const double sigma = 2.0, rho = 1.8, R = 8.0;
  for (int n : {2, 3}) {
    const double k = sigma * stiffness([&](double e) { return area_3d(n, R, e); });
    // phi = A r^n P_n, A = R^(2-n) eps'/n; (rho/2) int |grad phi|^2 dV = (rho/2) A^2 n R^(2n+1)
    // int P_n^2 dOmega by Green's theorem; here the angular integral is done numerically
    const double A = std::pow(R, 2 - n) / n;
    const double angular = integrate([&](double t) {
      return 2 * pi * std::pow(legendre(n, std::cos(t)), 2) * std::sin(t);
    }, 0, pi);
    const double inertia = rho * A * A * n * std::pow(R, 2 * n + 1) * angular;
    CHECK(std::sqrt(k / inertia) == Approx(capillary_frequency(3, n, sigma, rho, R)).epsilon(1e-5));
  }
}

TEST_CASE("viscous damping rate from the dissipation of the potential flow", "[analysis][theory]") {
  // phi = A r^n cos(n theta) = A Re (x + i y)^n in 2-D; phi = A (x^2 + y^2 - 2 z^2) in 3-D (n = 2).
  // Velocity gradient by finite differences on a polar/spherical grid, then
  // gamma = int 2 mu e:e / (4 KE) (energy decays at 2 gamma; <dissipation> = max / 2).
  const double mu = 0.5, rho = 1.83, R = 10.0, h = 1e-5;
  for (int n : {2, 3}) {
    auto phi = [&](double x, double y) {
      const double r = std::hypot(x, y), t = std::atan2(y, x);
      return std::pow(r, n) * std::cos(n * t);
    };
    double diss = 0, ke = 0;
    const int nr = 400, nt = 256;
    for (int i = 0; i < nr; ++i)
      for (int j = 0; j < nt; ++j) {
        const double r = (i + 0.5) * R / nr, t = 2 * pi * j / nt;
        const double x = r * std::cos(t), y = r * std::sin(t), dA = r * (R / nr) * (2 * pi / nt);
        auto u = [&](double px, double py) {
          return std::array<double, 2>{(phi(px + h, py) - phi(px - h, py)) / (2 * h),
                                       (phi(px, py + h) - phi(px, py - h)) / (2 * h)};
        };
        const auto ux1 = u(x + h, y), ux0 = u(x - h, y), uy1 = u(x, y + h), uy0 = u(x, y - h);
        const double exx = (ux1[0] - ux0[0]) / (2 * h), eyy = (uy1[1] - uy0[1]) / (2 * h);
        const double exy = 0.5 * ((uy1[0] - uy0[0]) + (ux1[1] - ux0[1])) / (2 * h);
        diss += 2 * mu * (exx * exx + eyy * eyy + 2 * exy * exy) * dA;
        const auto v = u(x, y);
        ke += 0.5 * rho * (v[0] * v[0] + v[1] * v[1]) * dA;
      }
    CHECK(diss / (4 * ke) == Approx(viscous_damping_rate(2, n, mu / rho, R)).epsilon(2e-3));
  }
  // 3-D, n = 2: e = diag(2, 2, -4) A, e:e = 24 A^2, |u|^2 = 4 (x^2 + y^2) + 16 z^2 (A = 1)
  const double diss3 = 2 * mu * 24 * 4.0 / 3 * pi * R * R * R;
  const double ke3 = 0.5 * rho * integrate([&](double r) {
    return (4 * 2.0 / 3 + 16.0 / 3) * r * r * 4 * pi * r * r;  // <x^2> = r^2/3 on the sphere
  }, 0, R);
  CHECK(diss3 / (4 * ke3) == Approx(viscous_damping_rate(3, 2, mu / rho, R)).epsilon(1e-9));
}

TEST_CASE("Laplace pressure and the inverse relations", "[analysis][theory]") {
  CHECK(laplace_pressure(2, 1.7, 12.5) == Approx(1.7 / 12.5));
  CHECK(laplace_pressure(3, 1.7, 12.5) == Approx(2 * 1.7 / 12.5));
  CHECK(surface_tension_from_pressure(3, laplace_pressure(3, 1.9, 7.0), 7.0) == Approx(1.9));
  for (int d : {2, 3}) {
    const double w = capillary_frequency(d, 2, 2.1, 1.83, 12.5);
    CHECK(surface_tension_from_frequency(d, 2, w, 1.83, 12.5) == Approx(2.1));
  }
}
