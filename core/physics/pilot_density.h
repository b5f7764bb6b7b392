// Pilot density of adaptive kernel estimation (Silverman 1986 sec. 5.3; paper eq. 14):
//   rho_hat_a = sum_b m_b W(r_ab, h0),  h0 = D * spacing fixed for the whole run,
// self term b = a included (total()). ADKE turns it into smoothing lengths (adke.h).
#pragma once

#include "core/pair_loop.h"

#include <cstddef>

namespace sphdrop {

struct PilotDensitySum {
  double rho_hat;
};

template <int D>
struct PilotDensity {
  using Out = PilotDensitySum;
  static constexpr PairRange range = PairRange::Pilot;
  static constexpr bool uses_gradient = false;
  const double* m;

  void operator()(const PairSample<D>& s, Out& a, Out& b) const {
    a.rho_hat += s.mb * s.w;
    b.rho_hat += s.ma * s.w;
  }
  /// With the self term m_a W(0, h0) = m_a w0.
  double total(std::size_t a, double w0, const Out& sum) const { return m[a] * w0 + sum.rho_hat; }
};

}  // namespace sphdrop
