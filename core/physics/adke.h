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
    const double exponent = inverted ? eps : -eps;
    return k * std::pow(rho_hat / g, exponent) * h0;
  }
};

}  // namespace sphdrop
