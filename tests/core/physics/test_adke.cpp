// ADKE's smoothing lengths (core/physics/adke.h): the form the engine uses, from the logs of
// the pilot densities, against the paper's formula h = k h0 (rho_hat / g)^s with std::pow.
#include "core/physics/adke.h"

#include <catch2/catch.hpp>

#include <cmath>

using sphdrop::AdaptiveKernel;

TEST_CASE("smoothing lengths from the logs equal k h0 (rho_hat / g)^s", "[adke]") {
  for (bool inverted : {false, true}) {
    for (double eps : {0.3, 0.6, 1.0}) {
      const AdaptiveKernel adke{2.25, 0.9, eps, inverted};
      CAPTURE(inverted, eps);
      CHECK(adke.exponent() == (inverted ? eps : -eps));
      const double g = 1.37;
      double worst = 0.0;
      for (double ratio = 0.02; ratio < 4.0; ratio *= 1.07) {
        const double rho_hat = ratio * g;
        const double paper = adke.smoothing_length(rho_hat, g);
        const double from_logs = adke.smoothing_length_from_logs(std::log(rho_hat), std::log(g));
        worst = std::max(worst, std::abs(from_logs - paper) / paper);
      }
      CHECK(worst < 1e-14);
      // lower density: longer kernels with the paper's sign, shorter inverted
      const double sparse = adke.smoothing_length_from_logs(std::log(0.5 * g), std::log(g));
      CHECK((inverted ? sparse < 0.9 * 2.25 : sparse > 0.9 * 2.25));
      CHECK(adke.smoothing_length_from_logs(std::log(g), std::log(g)) == Approx(0.9 * 2.25));
    }
  }
  const AdaptiveKernel fixed{2.25, 0.9, 0.0, false};
  CHECK(fixed.smoothing_length_from_logs(std::log(0.1), std::log(7.0)) == 0.9 * 2.25);
}
