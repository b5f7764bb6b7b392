// Cohesive (attractive) van der Waals pressure p_co = -a rho_bar^2 as a long-range force over the
// kernel of range H_ab = c h_ab (paper eqs. 9-10; Nugent & Posch 2000):
//   dv_a/dt |_co = 2a sum_b m_b grad_a W(r_ab, H_ab),
//   dU_a/dt |_co = a sum_b m_b (v_b - v_a) . grad_a W(r_ab, H_ab)   (= -a d rho_bar_a/dt),
// so that with U = (xi/2) k T - a rho_bar cohesion moves energy between the kinetic and the
// configurational parts and never changes T; the total energy is conserved exactly. The printed
// eq. (10) lost its coefficient; a (not 2a) is the one that conserves energy (spec A6).
#pragma once

#include "core/pair_loop.h"
#include "core/physics/rates.h"

namespace sphdrop {

template <int D>
struct CohesiveForce {
  template <class R>
  using OutOf = Rates<D, R>;
  using Out = OutOf<double>;
  using Vec = typename PairSample<D>::Vec;
  static constexpr PairRange range = PairRange::Cohesive;
  double a;  // the EOS's attraction
  const Vec* v;

  /// For one pair (PairSample) or four (LanePairSample).
  template <class Sample, class O>
  [[gnu::always_inline]] void operator()(const Sample& s, O& out_a, O& out_b) const {
    // force 2a m_b F_H dx on a and its reaction on b; work a m F_H v_ba.dx on both
    const auto force_a = 2.0 * a * s.mb * s.F, force_b = 2.0 * a * s.ma * s.F;
    const auto work_a = a * s.mb * s.F, work_b = a * s.ma * s.F;
    const auto v_dx = difference_dot(v, s);  // (v_b - v_a) . dx
    out_a.dUdt += work_a * v_dx;
    out_b.dUdt += work_b * v_dx;
    for (int d = 0; d < D; ++d) {
      out_a.acc[d] += force_a * s.dx[d];
      out_b.acc[d] -= force_b * s.dx[d];
    }
  }
  /// The force of b on a (m_a times b's part of dv_a/dt).
  Vec force_on_a(const PairSample<D>& s) const { return (2.0 * a * s.ma * s.mb * s.F) * s.dx; }
};

}  // namespace sphdrop
