// The repulsive pressure's momentum flux and work alone (the stress flux of viscous_stress.h
// with S = -p I), for `physics.second_derivatives = one_pass`, where viscosity and conduction
// are pair terms of their own (pair_viscosity.h, heat_conduction.h):
//   dv_a/dt |_p = - sum_b m_b (P_a + P_b) grad_a W(r_ab, h_ab),   P = p / rho^2,
//   dU_a/dt |_p = 1/2 sum_b m_b (P_a + P_b) (v_a - v_b) . grad_a W   (symmetric)
//              or P_a sum_b m_b (v_a - v_b) . grad_a W = P_a d rho_a/dt (asymmetric).
// Both work forms are per pair exactly the negative of the pair force's power.
#pragma once

#include "core/pair_loop.h"
#include "core/physics/rates.h"

namespace sphdrop {

template <int D>
struct PressureForce {
  using Out = Rates<D>;
  using Vec = typename PairSample<D>::Vec;
  static constexpr PairRange range = PairRange::Smoothing;
  const Vec* v;
  const double* pressure_over_rho2;  // P = p / rho^2
  bool symmetric_work;

  void operator()(const PairSample<D>& s, Out& a, Out& b) const {
    const double Pa = pressure_over_rho2[s.a], Pb = pressure_over_rho2[s.b];
    const double f = (Pa + Pb) * s.F;  // acceleration of a per m_b, along dx (negated)
    for (int d = 0; d < D; ++d) {
      a.acc[d] -= s.mb * f * s.dx[d];
      b.acc[d] += s.ma * f * s.dx[d];
    }
    const double compression = s.F * s.dx.dot(v[s.a] - v[s.b]);  // d rho/dt per m_b
    if (symmetric_work) {
      const double work = 0.5 * (Pa + Pb) * compression;
      a.dUdt += s.mb * work;
      b.dUdt += s.ma * work;
    } else {
      a.dUdt += s.mb * Pa * compression;
      b.dUdt += s.ma * Pb * compression;
    }
  }
  /// The force of b on a.
  Vec force_on_a(const PairSample<D>& s) const {
    return (-s.ma * s.mb * (pressure_over_rho2[s.a] + pressure_over_rho2[s.b]) * s.F) * s.dx;
  }
};

}  // namespace sphdrop
