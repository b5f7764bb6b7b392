// Newtonian stress with the repulsive van der Waals pressure (paper eq. 5, Nugent & Posch 2000):
//   S^ij = -p delta^ij + eta (G^ij + G^ji) + (zeta - (2/d) eta) G^kk delta^ij,
// with the velocity gradient G of gradients.h, and its momentum flux and work (paper eqs. 3-4,
// spec A5-A6), the second of the paper's two passes:
//   dv_a/dt |_S = sum_b m_b (S_a/rho_a^2 + S_b/rho_b^2) . grad_a W(r_ab, h_ab),
//   dU_a/dt |_S = 1/2 sum_b m_b (S_a/rho_a^2 + S_b/rho_b^2) : (v_b - v_a) grad_a W   (symmetric)
//              or (S_a : G_a) / rho_a                                               (asymmetric).
// Both work forms sum to minus the flux's power over all particles: energy is conserved exactly.
// The cohesive pressure is not part of S: it acts only through the long-range force (cohesion.h).
#pragma once

#include "core/pair_loop.h"
#include "core/physics/rates.h"

#include <Eigen/Core>

namespace sphdrop {

template <int D>
Eigen::Matrix<double, D, D> newtonian_stress(const Eigen::Matrix<double, D, D>& grad_v,
                                             double pressure, double shear_viscosity,
                                             double bulk_viscosity) {
  using Mat = Eigen::Matrix<double, D, D>;
  const double div_v = grad_v.trace();
  const double bulk_part =
      (bulk_viscosity - 2.0 / D * shear_viscosity) * div_v - pressure;
  return shear_viscosity * (grad_v + grad_v.transpose()) + bulk_part * Mat::Identity();
}

template <int D>
struct StressMomentumFlux {
  using Out = Rates<D>;
  using Vec = typename PairSample<D>::Vec;
  using Mat = Eigen::Matrix<double, D, D>;
  static constexpr PairRange range = PairRange::Smoothing;
  const Vec* v;
  const Mat* stress_over_rho2;  // S_a / rho_a^2
  bool symmetric_work;          // the 1/2 (a + b) pair form; else the engine adds (S_a : G_a)/rho_a

  Vec flux(const PairSample<D>& s) const {
    return (stress_over_rho2[s.a] + stress_over_rho2[s.b]) * (s.F * s.dx);
  }
  void operator()(const PairSample<D>& s, Out& a, Out& b) const {
    const Vec f = flux(s);
    for (int d = 0; d < D; ++d) {
      a.acc[d] += s.mb * f[d];
      b.acc[d] -= s.ma * f[d];
    }
    if (symmetric_work) {  // symmetric in (a, b)
      const double work = 0.5 * (v[s.b] - v[s.a]).dot(f);
      a.dUdt += s.mb * work;
      b.dUdt += s.ma * work;
    }
  }
  /// The force of b on a.
  Vec force_on_a(const PairSample<D>& s) const { return (s.ma * s.mb) * flux(s); }
  /// The asymmetric work of particle a: (S_a/rho_a^2) : sum_b m_b v_ba grad W = (S_a : G_a)/rho_a.
  static double asymmetric_work(double rho, const Mat& stress_over_rho2, const Mat& grad_v) {
    return rho * (stress_over_rho2.array() * grad_v.array()).sum();
  }
};

}  // namespace sphdrop
