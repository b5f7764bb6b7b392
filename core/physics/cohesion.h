// Cohesive (attractive) van der Waals pressure p_co = -a rho_bar^2 as a long-range force over the
// kernel of range H_ab = c h_ab (paper eqs. 9-10; Nugent & Posch 2000):
//   dv_a/dt |_co = 2a sum_b m_b grad_a W(r_ab, H_ab),
//   dU_a/dt |_co = a sum_b m_b (v_b - v_a) . grad_a W(r_ab, H_ab)   (= -a d rho_bar_a/dt),
// so that with U = (xi/2) k T - a rho_bar cohesion moves energy between the kinetic and the
// configurational parts and never changes T; the total energy is conserved exactly. The printed
// eq. (10) lost its coefficient; a (not 2a) is the one that conserves energy (spec A6).
#pragma once

#include <Eigen/Core>

namespace sphdrop {

struct CohesivePair {
  double force_factor;  // multiplies (x_a - x_b) in dv_a/dt
  double work_factor;   // multiplies (v_b - v_a).(x_a - x_b) in dU_a/dt
};

/// F_H = (1/r) dW/dr at the cohesive range, m_b the neighbour's mass.
inline CohesivePair cohesive_pair(double a, double m_b, double F_H) {
  return {2.0 * a * m_b * F_H, a * m_b * F_H};
}

}  // namespace sphdrop
