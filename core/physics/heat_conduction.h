// Fourier heat flux (paper eq. 6) in the two-pass form of Nugent & Posch (2000):
//   grad T_a = (1/rho_a) sum_b m_b (T_b - T_a) grad_a W(r_ab, h_ab)  (gradients.h),
//   q_a = -kappa grad T_a,
//   dU_a/dt |_heat = - sum_b m_b (q_a/rho_a^2 + q_b/rho_b^2) . grad_a W(r_ab, h_ab),
// the SPH form of -(1/rho) div q, antisymmetric in (a, b) so that heat is conserved exactly.
#pragma once

#include "core/pair_loop.h"
#include "core/physics/rates.h"

#include <Eigen/Core>

namespace sphdrop {

template <int D>
Eigen::Matrix<double, D, 1> fourier_heat_flux(const Eigen::Matrix<double, D, 1>& grad_T,
                                              double conductivity) {
  return -conductivity * grad_T;
}

template <int D>
struct HeatFlux {
  using Out = Rates<D>;
  using Vec = typename PairSample<D>::Vec;
  static constexpr PairRange range = PairRange::Smoothing;
  const double* m;
  const Vec* heat_over_rho2;  // q_a / rho_a^2

  void operator()(const PairSample<D>& s, Out& a, Out& b) const {
    const double heat = (heat_over_rho2[s.a] + heat_over_rho2[s.b]).dot(s.F * s.dx);
    a.dUdt -= m[s.b] * heat;
    b.dUdt += m[s.a] * heat;
  }
};

}  // namespace sphdrop
