// Fourier heat flux (paper eq. 6). Two passes, as in Nugent & Posch (2000) and the paper
// (`physics.second_derivatives = two_pass`):
//   grad T_a = (1/rho_a) sum_b m_b (T_b - T_a) grad_a W(r_ab, h_ab)  (gradients.h),
//   q_a = -kappa grad T_a,
//   dU_a/dt |_heat = - sum_b m_b (q_a/rho_a^2 + q_b/rho_b^2) . grad_a W(r_ab, h_ab),
// the SPH form of -(1/rho) div q, antisymmetric in (a, b) so that heat is conserved exactly. A
// temperature that alternates from particle to particle has grad T = 0 on a lattice: the two
// passes do not see it. One pass (`one_pass`; Cleary & Monaghan, JCP 148 (1999) 227, eq. 9
// with kappa uniform and no r^2 + eta^2 regularisation, F being finite at r = 0):
//   dU_a/dt |_heat = sum_b m_b / (rho_a rho_b) 2 kappa (T_a - T_b) F_ab,
// which tends to kappa lap T / rho_a for smooth T, is antisymmetric per pair, and damps every
// mode that differs from particle to particle.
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
  const Vec* heat_over_rho2;  // q_a / rho_a^2

  void operator()(const PairSample<D>& s, Out& a, Out& b) const {
    const double heat = (heat_over_rho2[s.a] + heat_over_rho2[s.b]).dot(s.F * s.dx);
    a.dUdt -= s.mb * heat;
    b.dUdt += s.ma * heat;
  }
};

}  // namespace sphdrop

namespace sphdrop {

template <int D>
struct ClearyMonaghanConduction {
  using Out = Rates<D>;
  static constexpr PairRange range = PairRange::Smoothing;
  const double* T;
  const double* rho;
  double conductivity;

  void operator()(const PairSample<D>& s, Out& a, Out& b) const {
    const double flow =
        2.0 * conductivity * (T[s.a] - T[s.b]) * s.F / (rho[s.a] * rho[s.b]);  // into a, per m_b
    a.dUdt += s.mb * flow;
    b.dUdt -= s.ma * flow;
  }
};

}  // namespace sphdrop
