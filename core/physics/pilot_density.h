// Pilot density of adaptive kernel estimation (Silverman 1986 sec. 5.3; paper eq. 14):
//   rho_hat_a = sum_b m_b W(r_ab, h0),  h0 = D * spacing fixed for the whole run,
// self term b = a included (total()). ADKE turns it into smoothing lengths (adke.h).
#pragma once

#include "core/pair_loop.h"

#include <cstddef>

namespace sphdrop {

template <class R = double>  // double, or Lanes for four pairs at once
struct PilotDensityOf {
  R rho_hat;
};
using PilotDensitySum = PilotDensityOf<>;

template <int D>
struct PilotDensity {
  template <class R>
  using OutOf = PilotDensityOf<R>;
  using Out = OutOf<double>;
  static constexpr PairRange range = PairRange::Pilot;
  static constexpr bool uses_gradient = false;
  const double* m;

  template <class Sample, class O>
  [[gnu::always_inline]] void operator()(const Sample& s, O& a, O& b) const {
    a.rho_hat += s.mb * s.w;
    b.rho_hat += s.ma * s.w;
  }
  /// With the self term m_a W(0, h0) = m_a w0.
  double total(std::size_t a, double w0, const Out& sum) const { return m[a] * w0 + sum.rho_hat; }
};

}  // namespace sphdrop
