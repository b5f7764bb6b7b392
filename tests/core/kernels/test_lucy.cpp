#include "core/kernels/lucy.h"

#include <catch2/catch.hpp>

#include <cmath>

using sphdrop::LucyKernel;

namespace {
constexpr double pi = 3.14159265358979323846;

// Simpson quadrature of f on [0, b]
template <class F>
double simpson(F f, double b, int n = 2000) {
  const double dx = b / n;
  double s = f(0.0) + f(b);
  for (int i = 1; i < n; ++i) s += f(i * dx) * (i % 2 ? 4.0 : 2.0);
  return s * dx / 3.0;
}
}  // namespace

TEMPLATE_TEST_CASE_SIG("Lucy kernel integrates to one", "[kernel]", ((int D), D), 2, 3) {
  for (double h : {0.5, 2.25, 4.5}) {
    const double shell = D == 2 ? 2.0 * pi : 4.0 * pi;
    const double integral = simpson(
        [&](double r) { return shell * std::pow(r, D - 1) * LucyKernel<D>::value(r, h); }, h);
    CHECK(integral == Approx(1.0).epsilon(1e-10));
  }
}

TEST_CASE("Lucy kernel central value matches the spec (V2)", "[kernel]") {
  CHECK(LucyKernel<2>::value(0.0, 2.25) == Approx(0.314380).epsilon(1e-5));
  CHECK(LucyKernel<3>::value(0.0, 1.0) == Approx(105.0 / (16.0 * pi)));
  CHECK(LucyKernel<2>::value(2.25, 2.25) == 0.0);
  CHECK(LucyKernel<2>::value(3.0, 2.25) == 0.0);
}

TEMPLATE_TEST_CASE_SIG("Lucy kernel derivative equals a finite difference", "[kernel]",
                       ((int D), D), 2, 3) {
  const double h = 1.7, eps = 1e-6;
  for (double r = 0.05; r < h; r += 0.1) {
    const double fd =
        (LucyKernel<D>::value(r + eps, h) - LucyKernel<D>::value(r - eps, h)) / (2 * eps);
    CHECK(LucyKernel<D>::radial_derivative(r, h) == Approx(fd).epsilon(1e-7));
    CHECK(LucyKernel<D>::gradient_factor(r, h) * r ==
          Approx(LucyKernel<D>::radial_derivative(r, h)).epsilon(1e-12));
    CHECK(LucyKernel<D>::value(r, h) >= 0.0);
  }
  // F(0) is finite and equals the limit of dW/dr / r
  const double f0 = LucyKernel<D>::gradient_factor(0.0, h);
  CHECK(std::isfinite(f0));
  CHECK(f0 == Approx(LucyKernel<D>::radial_derivative(1e-7, h) / 1e-7).epsilon(1e-5));
}
