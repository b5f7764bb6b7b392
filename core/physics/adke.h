// Adaptive density kernel estimation (Silverman 1986 sec. 5.3; paper eqs. 14-15):
//   pilot density  rho_hat_a = sum_b m_b W(r_ab, h0),  h0 = D * spacing,
//   geometric mean log g = (1/N) sum_b log rho_hat_b,
//   bandwidth      lambda_a = k (rho_hat_a / g)^(-eps),  h_a = lambda_a h0.
// The `inverted` sign uses ^(+eps), giving smaller kernels where the density is low, which is
// what the paper's prose describes (see docs/validation.md, V5).
#pragma once

#include <cmath>

namespace sphdrop {

struct AdaptiveKernel {
  double h0{}, k{}, eps{};
  bool inverted{};

  double smoothing_length(double rho_hat, double g) const {
    if (eps == 0.0) return k * h0;
    return k * std::pow(rho_hat / g, exponent()) * h0;
  }
  /// The same from log rho_hat and log g, k h0 exp(s (log rho_hat - log g)): one exp in place of
  /// a pow, with the logs the geometric mean takes anyway. Equal to round-off (~1e-15). R: double,
  /// or Lanes for four particles at once (core/lanes.h's exp).
  template <class R>
  R smoothing_length_from_logs(R log_rho_hat, double log_g) const {
    if (eps == 0.0) return R(k * h0);
    using std::exp;
    return k * exp(exponent() * (log_rho_hat - log_g)) * h0;
  }
  /// s in (rho_hat / g)^s.
  double exponent() const { return inverted ? eps : -eps; }
};

}  // namespace sphdrop
