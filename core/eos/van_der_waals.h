// van der Waals fluid split as in Nugent & Posch, PRE 62 (2000) 4968, and paper eqs. (7)-(8):
//   repulsive pressure   p    = rho k T / (1 - b rho)   (enters the stress tensor),
//   cohesive pressure    p_co = -a rho_bar^2            (enters only as the long-range force),
//   caloric equation     U    = (xi/2) k T - a rho_bar, so T = (U + a rho_bar) / (xi k / 2).
// Critical point: rho_c = 1/(3b), T_c = 8a/(27 b k), p_c = a/(27 b^2).
#pragma once

#include <cmath>
#include <functional>
#include <string>

namespace sphdrop {

struct VanDerWaals {
  static constexpr const char* name = "van_der_waals";
  double a{}, b{}, k_B{};  // attraction, co-volume, Boltzmann constant (per unit mass)
  int dof{};

  /// From the `fluid.*` constants of a configuration (fluid.a, fluid.b, fluid.k_B, fluid.dof).
  static VanDerWaals from_constants(const std::function<double(const std::string&)>& constant) {
    return {constant("a"), constant("b"), constant("k_B"), static_cast<int>(constant("dof"))};
  }

  // ---- what the engine uses (the interface every equation of state provides) ----
  /// Coefficient a of the cohesive pressure -a rho_bar^2 (the long-range force, cohesion.h).
  double attraction() const { return a; }
  /// The density the EOS cannot reach (a run fails there).
  double density_limit() const { return 1.0 / b; }
  double heat_capacity() const { return 0.5 * dof * k_B; }  // c_v = (xi/2) k
  double repulsive_pressure(double rho, double T) const { return rho * k_B * T / (1.0 - b * rho); }
  double temperature(double U, double rho_bar) const { return (U + a * rho_bar) / heat_capacity(); }
  double internal_energy(double T, double rho_bar) const {
    return heat_capacity() * T - a * rho_bar;
  }

  // ---- thermodynamics of the homogeneous fluid (validation, analysis) ----
  double cohesive_pressure(double rho_bar) const { return -a * rho_bar * rho_bar; }
  /// The full vdW pressure at one density (p + p_co with rho_bar = rho).
  double pressure(double rho, double T) const {
    return repulsive_pressure(rho, T) + cohesive_pressure(rho);
  }
  /// (dp/drho)_T of the full vdW pressure.
  double dp_drho(double rho, double T) const {
    const double s = 1.0 - b * rho;
    return k_B * T / (s * s) - 2.0 * a * rho;
  }
  /// Chemical potential per unit mass (up to a function of T).
  double chemical_potential(double rho, double T) const {
    return -k_B * T * std::log(1.0 / rho - b) + k_B * T / (1.0 - b * rho) - 2.0 * a * rho;
  }
  double critical_density() const { return 1.0 / (3.0 * b); }
  double critical_temperature() const { return 8.0 * a / (27.0 * b * k_B); }
  double critical_pressure() const { return a / (27.0 * b * b); }
};

/// Liquid and vapour densities in coexistence at temperature T (Maxwell construction: equal
/// pressure and chemical potential), by Newton iteration on the two densities.
struct Coexistence {
  double rho_liquid, rho_vapour, pressure;
};
Coexistence coexistence(const VanDerWaals& eos, double T);

/// The two spinodal densities (dp/drho = 0) at temperature T below T_c.
struct Spinodal {
  double rho_low, rho_high;
};
Spinodal spinodal(const VanDerWaals& eos, double T);

}  // namespace sphdrop
