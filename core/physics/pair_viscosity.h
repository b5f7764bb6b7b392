// Viscosity in one pass (`physics.second_derivatives = one_pass`): the pair force of
// Espanol & Revenga, PRE 67 (2003) 026705 (their eq. 22 for d = 3), written for d dimensions,
//   dv_a/dt |_visc = sum_b m_b / (rho_a rho_b) (-F_ab) [A v_ba + B e_ab (e_ab . v_ba)],
//   A = (1 + 2/d) eta - zeta,  B = (d + 2) (zeta + (1 - 2/d) eta),
// with F = (1/r) dW/dr <= 0, e = (x_a - x_b)/r, v_ba = v_b - v_a. For smooth v the sum tends to
// (1/rho)[A/2 lap v + B/(2(d+2)) (lap v + 2 grad div v)] = (1/rho)(eta lap v + (zeta + (1 - 2/d)
// eta) grad div v) = (1/rho) div S_visc, the Newtonian stress of paper eq. 5. With zeta = 0 and
// B -> 0 it is Morris, Fox & Zhu, JCP 136 (1997) 214. The pair force is antisymmetric (momentum
// exact); the power it takes from the pair,
//   Q_ab = m_a m_b / (rho_a rho_b) (-F_ab) [A |v_ba|^2 + B (e_ab . v_ba)^2]  >= 0 for A >= 0,
// is given to the two particles as heat, half each: energy is conserved exactly per pair, and
// a velocity field that alternates from particle to particle is damped (no null space).
#pragma once

#include "core/pair_loop.h"
#include "core/physics/rates.h"

namespace sphdrop {

/// A and B of the pair viscosity for shear and bulk viscosity in d dimensions.
struct PairViscosityCoefficients {
  double A, B;
  static PairViscosityCoefficients of(int d, double eta, double zeta) {
    return {(1.0 + 2.0 / d) * eta - zeta, (d + 2.0) * (zeta + (1.0 - 2.0 / d) * eta)};
  }
};

template <int D>
struct PairViscosity {
  using Out = Rates<D>;
  using Vec = typename PairSample<D>::Vec;
  static constexpr PairRange range = PairRange::Smoothing;
  const Vec* v;
  const double* rho;
  PairViscosityCoefficients k;

  /// The force of b on a over m_a m_b: -F/(rho_a rho_b) [A v_ba + B e (e . v_ba)].
  Vec force_per_masses(const PairSample<D>& s, const Vec& v_ba) const {
    const double weight = -s.F / (rho[s.a] * rho[s.b]);
    const double along = s.dx.dot(v_ba) / s.dx.squaredNorm();
    return weight * (k.A * v_ba + (k.B * along) * s.dx);
  }
  /// The force of b on a.
  Vec force_on_a(const PairSample<D>& s) const {
    return (s.ma * s.mb) * force_per_masses(s, v[s.b] - v[s.a]);
  }
  /// Two divisions a pair (the densities, r^2); the masses multiply (with the force divided by
  /// them, six more divisions a pair in 2-D made one_pass slower than two_pass).
  void operator()(const PairSample<D>& s, Out& a, Out& b) const {
    const Vec v_ba = v[s.b] - v[s.a];
    const Vec f = force_per_masses(s, v_ba);
    const double heat = 0.5 * f.dot(v_ba);  // half of Q_ab each, over m_a m_b
    for (int d = 0; d < D; ++d) {
      a.acc[d] += s.mb * f[d];
      b.acc[d] -= s.ma * f[d];
    }
    a.dUdt += s.mb * heat;
    b.dUdt += s.ma * heat;
  }
};

}  // namespace sphdrop
