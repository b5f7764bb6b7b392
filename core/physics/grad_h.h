// Consistent ADKE: the terms from dh_a/dx (`kernel.adke.grad_h = true`; derivation in
// docs/physics.md, "Forces that are the gradient of the energy"). With
//   h_a = k h0 (rho_hat_a / g)^s   (s = -eps literal, +eps inverted; g the geometric mean),
//   dh_a/dx_i = s h_a (d ln rho_hat_a/dx_i - (1/N) sum_c d ln rho_hat_c/dx_i),
// the potential energy E_pot = sum m U_rep(rho, entropy) - a sum m rho_bar depends on h_a with
//   Lambda_a = dE_pot/dh_a = Pi_a - a Omega_a,
//   Pi_a    = 1/2 m_a sum_b m_b (P_a + P_b) dW(r_ab, h_ab)/dh     (P = p/rho^2, b = a included),
//   Omega_a = c m_a sum_b m_b dW(r_ab, H_ab)/dH,
// and its gradient adds the pairwise antisymmetric force on a
//   F_a = - sum_b (psi_a m_b + psi_b m_a) F(r_ab, h0) (x_a - x_b),
//   psi_a = s (Lambda_a h_a - <Lambda h>) / rho_hat_a,
// over the pilot pairs. The energy equation gets the matching rates through
//   dh_a/dt = s h_a (d rho_hat_a/dt / rho_hat_a - <d rho_hat/dt / rho_hat>),
//   d rho_hat_a/dt = sum_b m_b F(r_ab, h0) (x_a - x_b).(v_a - v_b):
// the cohesive work becomes -a d rho_bar_a/dt in full (cohesion never changes T) and the
// pressure work P_a d rho_a/dt in full, so that with eta = zeta = kappa = 0 the forces are minus
// the gradient of the energy that is conserved.
#pragma once

#include "core/pair_loop.h"
#include "core/physics/rates.h"

namespace sphdrop {

template <class R = double>  // double, or Lanes for four pairs at once
struct PilotDensityRateOf {
  R rho_hat_dot;  // d rho_hat / dt
};
using PilotDensityRateSum = PilotDensityRateOf<>;
template <class R = double>
struct CohesiveRangeSensitivityOf {
  R dW;  // sum_b m_b dW(r_ab, H_ab)/dH
};
using CohesiveRangeSensitivitySum = CohesiveRangeSensitivityOf<>;
struct PressureSensitivitySum {
  double pi;    // sum_b m_b (P_a + P_b)/2 dW(r_ab, h_ab)/dh
  double work;  // the pressure work's dh/dt part (form as the stress work's)
};

template <int D>
struct PilotDensityRate {
  template <class R>
  using OutOf = PilotDensityRateOf<R>;
  using Out = OutOf<double>;
  using Vec = typename PairSample<D>::Vec;
  static constexpr PairRange range = PairRange::Pilot;
  const Vec* v;

  template <class Sample, class O>
  [[gnu::always_inline]] void operator()(const Sample& s, O& a, O& b) const {
    const auto rate = -s.F * difference_dot(v, s);  // F (x_a - x_b).(v_a - v_b), symmetric
    a.rho_hat_dot += s.mb * rate;
    b.rho_hat_dot += s.ma * rate;
  }
};

template <int D>
struct CohesiveRangeSensitivity {
  template <class R>
  using OutOf = CohesiveRangeSensitivityOf<R>;
  using Out = OutOf<double>;
  static constexpr PairRange range = PairRange::Cohesive;
  static constexpr bool uses_h_derivative = true;

  template <class Sample, class O>
  [[gnu::always_inline]] void operator()(const Sample& s, O& a, O& b) const {
    a.dW += s.mb * s.dWdh;
    b.dW += s.ma * s.dWdh;
  }
};

/// The dh/dt part of the cohesive work -a d rho_bar_a/dt,
///   -a c/2 sum_b m_b dW(r_ab, H_ab)/dH (dh_a/dt + dh_b/dt)   (b = a included),
/// its dh_b/dt half, added to the pass's dU/dt: q_b dW/dH with q_b = -a c m_b (dh_b/dt) / 2. The
/// dh_a/dt half is -a c/2 (dh_a/dt) times CohesiveRangeSensitivity's sum and the self term.
template <int D>
struct CohesiveRangeWork {
  template <class R>
  using OutOf = Rates<D, R>;
  using Out = OutOf<double>;
  static constexpr PairRange range = PairRange::Cohesive;
  static constexpr bool uses_h_derivative = true;
  const double* q;  // -a c m (dh/dt) / 2 of every particle

  /// q_a of a particle of mass m with dh_a/dt = h_dot (attraction a, H = c h).
  static double weight(double attraction, double c, double m, double h_dot) {
    return -0.5 * attraction * c * m * h_dot;
  }

  template <class Sample, class O>
  [[gnu::always_inline]] void operator()(const Sample& s, O& a, O& b) const {
    a.dUdt += of_b(q, s) * s.dWdh;
    b.dUdt += of_a(q, s) * s.dWdh;
  }
};

template <int D>
struct PressureSensitivity {
  using Out = PressureSensitivitySum;
  static constexpr PairRange range = PairRange::Smoothing;
  static constexpr bool uses_h_derivative = true;
  const double* pressure_over_rho2;  // P = p/rho^2
  const double* h_dot;
  bool symmetric_work;

  void operator()(const PairSample<D>& s, Out& a, Out& b) const {
    const double Pa = pressure_over_rho2[s.a], Pb = pressure_over_rho2[s.b];
    const double mean_P_dW = 0.5 * (Pa + Pb) * s.dWdh;
    a.pi += s.mb * mean_P_dW;
    b.pi += s.ma * mean_P_dW;
    const double half_hdot = 0.5 * (h_dot[s.a] + h_dot[s.b]);
    if (symmetric_work) {
      a.work += s.mb * mean_P_dW * half_hdot;
      b.work += s.ma * mean_P_dW * half_hdot;
    } else {
      a.work += s.mb * Pa * s.dWdh * half_hdot;
      b.work += s.ma * Pb * s.dWdh * half_hdot;
    }
  }
};

/// The dh/dx force (not yet divided by the mass: the pass's finish does that once per particle).
template <int D, class R = double>  // double, or Lanes for four pairs at once
struct GradHForceOf {
  R force[D];
};
template <int D>
using GradHForceSum = GradHForceOf<D>;

template <int D>
struct GradHForce {
  template <class R>
  using OutOf = GradHForceOf<D, R>;
  using Out = OutOf<double>;
  static constexpr PairRange range = PairRange::Pilot;
  const double* psi;

  template <class Sample, class O>
  [[gnu::always_inline]] void operator()(const Sample& s, O& a, O& b) const {
    const auto f = (of_a(psi, s) * s.mb + of_b(psi, s) * s.ma) * s.F;
    for (int d = 0; d < D; ++d) {
      a.force[d] -= f * s.dx[d];
      b.force[d] += f * s.dx[d];
    }
  }
};

}  // namespace sphdrop
