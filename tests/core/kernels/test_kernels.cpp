// Every kernel of KernelList in 2-D and 3-D: normalisation by quadrature, dW/dr, F = (1/r) dW/dr
// and dW/dh against finite differences, compact support, positivity; then each kernel's
// published central value.
#include "core/kernels/kernels.h"
#include "core/kernels/scaling.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <tuple>

using namespace sphdrop;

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

// std::tuple<K<2>..., K<3>...> for every kernel of the list
template <template <int> class... Kernels>
std::tuple<Kernels<2>..., Kernels<3>...> every_dimension(KernelTemplates<Kernels...>);
using EveryKernel = decltype(every_dimension(KernelList{}));
}  // namespace

TEMPLATE_LIST_TEST_CASE("kernel integrates to one", "[kernel]", EveryKernel) {
  constexpr int D = TestType::dimension;
  for (double h : {0.5, 2.25, 4.5}) {
    const double shell = D == 2 ? 2.0 * pi : 4.0 * pi;
    const double integral = simpson(
        [&](double r) { return shell * std::pow(r, D - 1) * TestType::value(r, h); }, h);
    CAPTURE(TestType::name, D, h);
    CHECK(integral == Approx(1.0).epsilon(1e-10));
  }
}

TEMPLATE_LIST_TEST_CASE("kernel derivatives equal finite differences", "[kernel]", EveryKernel) {
  constexpr int D = TestType::dimension;
  const double h = 1.7, eps = 1e-6;
  CAPTURE(TestType::name, D);
  for (double r = 0.05; r < h; r += 0.1) {
    CAPTURE(r);
    const double fd_r = (TestType::value(r + eps, h) - TestType::value(r - eps, h)) / (2 * eps);
    CHECK(TestType::radial_derivative(r, h) == Approx(fd_r).epsilon(1e-7));
    CHECK(TestType::gradient_factor(r, h) * r ==
          Approx(TestType::radial_derivative(r, h)).epsilon(1e-12));
    const double fd_h = (TestType::value(r, h + eps) - TestType::value(r, h - eps)) / (2 * eps);
    CHECK(TestType::h_derivative(r, h) == Approx(fd_h).epsilon(1e-7).margin(1e-12));
    // the fused evaluation agrees with the separate ones
    const auto both = TestType::value_and_factor_inv(r, 1.0 / h);
    CHECK(both.value == Approx(TestType::value(r, h)).epsilon(1e-14));
    CHECK(both.factor == Approx(TestType::gradient_factor(r, h)).epsilon(1e-14));
    // the pair loops take dW/dh from W and F by the kernel family's scaling (scaling.h)
    CHECK(h_derivative_from_scaling<D>(both.value, both.factor, r * r, 1.0 / h) ==
          Approx(TestType::h_derivative(r, h)).epsilon(1e-12).margin(1e-15));
  }
  // F(0) is finite and equals the limit of dW/dr / r; dW/dh(0) = -d W(0)/h
  const double f0 = TestType::gradient_factor(0.0, h);
  CHECK(std::isfinite(f0));
  CHECK(f0 == Approx(TestType::radial_derivative(1e-7, h) / 1e-7).epsilon(1e-5));
  CHECK(TestType::h_derivative(0.0, h) == Approx(-D * TestType::value(0.0, h) / h).epsilon(1e-14));
}

TEMPLATE_LIST_TEST_CASE("kernel has compact support and is positive inside", "[kernel]",
                        EveryKernel) {
  const double h = 2.25;
  CAPTURE(TestType::name);
  for (double r = 0.0; r < h; r += h / 200) {
    CHECK(TestType::value(r, h) > 0.0);
    CHECK(TestType::radial_derivative(r, h) <= 0.0);  // monotone
  }
  for (double r : {h, 1.0001 * h, 2 * h, 10 * h}) {
    CHECK(TestType::value(r, h) == 0.0);
    CHECK(TestType::radial_derivative(r, h) == 0.0);
    CHECK(TestType::gradient_factor(r, h) == 0.0);
    CHECK(TestType::h_derivative(r, h) == 0.0);
  }
  // W and dW/dr go to zero continuously at the edge
  CHECK(TestType::value(0.999999 * h, h) < 1e-12);
  CHECK(std::abs(TestType::radial_derivative(0.999999 * h, h)) < 1e-9);
}

TEST_CASE("kernel central values (V2 and Dehnen & Aly 2012, table 1)", "[kernel]") {
  CHECK(LucyKernel<2>::value(0.0, 2.25) == Approx(0.314380).epsilon(1e-5));
  CHECK(LucyKernel<3>::value(0.0, 1.0) == Approx(105.0 / (16.0 * pi)));
  CHECK(WendlandC2Kernel<2>::value(0.0, 1.0) == Approx(7.0 / pi));
  CHECK(WendlandC2Kernel<3>::value(0.0, 1.0) == Approx(21.0 / (2.0 * pi)));
}

TEST_CASE("kernels are chosen by name", "[kernel]") {
  CHECK(kernel_names() == std::vector<std::string>{"lucy", "wendland_c2"});
  CHECK(with_kernel<2>("wendland_c2", [](auto k) { return std::string(decltype(k)::name); }) ==
        "wendland_c2");
  CHECK(with_kernel<3>("lucy", [](auto k) { return decltype(k)::norm; }) ==
        Approx(105.0 / (16.0 * pi)));
  CHECK_THROWS_AS(with_kernel<2>("cubic", [](auto) { return 0; }), std::invalid_argument);
}
