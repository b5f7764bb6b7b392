// Summation densities (paper eq. 1) with the pair smoothing lengths h_ab = (h_a + h_b)/2 and
// the cohesive range H_ab = c h_ab (c = 2 in the paper, Nugent & Posch 2000):
//   SPH density       rho_a     = sum_b m_b W(r_ab, h_ab),
//   cohesive density  rho_bar_a = sum_b m_b W(r_ab, H_ab),
// self terms b = a included (total(): m_a W(0, h_a) and m_a W(0, c h_a)).
#pragma once

#include "core/pair_loop.h"

#include <cstddef>

namespace sphdrop {

template <class R = double>  // double, or Lanes for four pairs at once
struct SmoothedDensityOf {
  R rho;
};
using SmoothedDensitySum = SmoothedDensityOf<>;
template <class R = double>
struct CohesiveDensityOf {
  R rho_bar;
};
using CohesiveDensitySum = CohesiveDensityOf<>;

template <int D>
struct SummationDensity {
  template <class R>
  using OutOf = SmoothedDensityOf<R>;
  using Out = OutOf<double>;
  static constexpr PairRange range = PairRange::Smoothing;
  const double* m;

  template <class Sample, class O>
  [[gnu::always_inline]] void operator()(const Sample& s, O& a, O& b) const {
    a.rho += s.mb * s.w;
    b.rho += s.ma * s.w;
  }
  /// With the self term m_a W(0, h_a) = m_a w0.
  double total(std::size_t a, double w0, const Out& sum) const { return m[a] * w0 + sum.rho; }
};

template <int D>
struct CohesiveDensity {
  template <class R>
  using OutOf = CohesiveDensityOf<R>;
  using Out = OutOf<double>;
  static constexpr PairRange range = PairRange::Cohesive;
  const double* m;

  template <class Sample, class O>
  [[gnu::always_inline]] void operator()(const Sample& s, O& a, O& b) const {
    a.rho_bar += s.mb * s.w;
    b.rho_bar += s.ma * s.w;
  }
  /// With the self term m_a W(0, c h_a) = m_a w0.
  double total(std::size_t a, double w0, const Out& sum) const { return m[a] * w0 + sum.rho_bar; }
};

}  // namespace sphdrop
