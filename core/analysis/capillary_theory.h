// Linear theory of a free liquid drop that the validation studies compare with (derivations
// in docs/theory.md). n is the mode number (n = 2: the ellipse), sigma the surface tension,
// rho the liquid density, R the drop radius, nu = eta / rho the kinematic viscosity.
//
//   capillary frequency, 2-D drop (a liquid column, Rayleigh, Proc. R. Soc. Lond. 29 (1879) 71):
//       omega^2 = n (n^2 - 1) sigma / (rho R^3)
//   capillary frequency, 3-D drop (Rayleigh 1879, same paper; Lamb, Hydrodynamics, sec. 275):
//       omega^2 = n (n - 1) (n + 2) sigma / (rho R^3)
//   viscous amplitude damping rate, weak damping (gamma << omega), from the dissipation of the
//   irrotational mode (Lamb, Hydrodynamics, 6th ed. 1932, sec. 355; the 2-D case by the same
//   method in docs/theory.md):
//       2-D: gamma = 2 n (n - 1) nu / R^2          3-D: gamma = (n - 1)(2n + 1) nu / R^2
//   Laplace pressure jump (Young-Laplace): Delta P = sigma / R in 2-D, 2 sigma / R in 3-D.
#pragma once

#include <cmath>

namespace sphdrop::analysis::theory {

inline double capillary_frequency(int dimension, int n, double sigma, double rho, double R) {
  const double k = dimension == 2 ? n * (n * n - 1.0) : n * (n - 1.0) * (n + 2.0);
  return std::sqrt(k * sigma / (rho * R * R * R));
}

inline double viscous_damping_rate(int dimension, int n, double nu, double R) {
  const double k = dimension == 2 ? 2.0 * n * (n - 1.0) : (n - 1.0) * (2.0 * n + 1.0);
  return k * nu / (R * R);
}

inline double laplace_pressure(int dimension, double sigma, double R) {
  return (dimension - 1) * sigma / R;
}

/// sigma from a measured core pressure (inverse of laplace_pressure).
inline double surface_tension_from_pressure(int dimension, double pressure, double R) {
  return pressure * R / (dimension - 1);
}

/// sigma that makes the capillary frequency equal omega (inverse of capillary_frequency).
inline double surface_tension_from_frequency(int dimension, int n, double omega, double rho,
                                             double R) {
  const double k = dimension == 2 ? n * (n * n - 1.0) : n * (n - 1.0) * (n + 2.0);
  return omega * omega * rho * R * R * R / k;
}

}  // namespace sphdrop::analysis::theory
