// Per-particle first derivatives by the SPH difference estimator (Nugent & Posch 2000; spec C11),
// the first of the two passes of the paper's second derivatives:
//   G_a^ij = (dv^i/dx^j)_a = (1/rho_a) sum_b m_b (v_b^i - v_a^i) d_j W(r_ab, h_ab),
//   (grad T)_a         = (1/rho_a) sum_b m_b (T_b - T_a) grad_a W(r_ab, h_ab).
// The terms give the sums; the engine divides by rho_a.
#pragma once

#include "core/pair_loop.h"

namespace sphdrop {

template <int D>
struct VelocityGradientSum {
  double G[D * D];  // row-major: G[i * D + j] = sum m_b v_ba^i d_j W
};
template <int D>
struct TemperatureGradientSum {
  double grad_T[D];
};

template <int D>
struct VelocityGradient {
  using Out = VelocityGradientSum<D>;
  using Vec = typename PairSample<D>::Vec;
  static constexpr PairRange range = PairRange::Smoothing;
  const Vec* v;

  void operator()(const PairSample<D>& s, Out& a, Out& b) const {
    const Vec grad_w = s.F * s.dx;  // grad_a W_ab = -grad_b W_ba
    const Vec v_ba = v[s.b] - v[s.a];
    for (int i = 0; i < D; ++i)
      for (int j = 0; j < D; ++j) {
        const double X = v_ba[i] * grad_w[j];
        a.G[i * D + j] += s.mb * X;
        b.G[i * D + j] += s.ma * X;
      }
  }
};

template <int D>
struct TemperatureGradient {
  using Out = TemperatureGradientSum<D>;
  using Vec = typename PairSample<D>::Vec;
  static constexpr PairRange range = PairRange::Smoothing;
  const double* T;

  void operator()(const PairSample<D>& s, Out& a, Out& b) const {
    const Vec grad_w = s.F * s.dx;
    const double T_ba = T[s.b] - T[s.a];
    for (int i = 0; i < D; ++i) {
      a.grad_T[i] += s.mb * T_ba * grad_w[i];
      b.grad_T[i] += s.ma * T_ba * grad_w[i];
    }
  }
};

}  // namespace sphdrop
