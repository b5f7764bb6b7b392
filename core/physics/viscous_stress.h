// Newtonian stress with the repulsive van der Waals pressure (paper eq. 5, Nugent & Posch 2000):
//   S^ij = -p delta^ij + eta (G^ij + G^ji) + (zeta - (2/d) eta) G^kk delta^ij,
// with the velocity gradient G^ij = dv^i/dx^j estimated per particle as
//   G_a^ij = (1/rho_a) sum_b m_b (v_b^i - v_a^i) d_j W(r_ab, h_ab).
// The cohesive pressure is not part of S: it acts only through the long-range force (cohesion.h).
#pragma once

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

}  // namespace sphdrop
