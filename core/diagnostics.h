// Global diagnostics of a run: energies, momentum, centre of mass, shape (inertia tensor about
// the centre of mass), equivalent radius and the ranges of T, rho and h.
//   E_kin = sum m |v|^2 / 2,  E_th = sum m (xi/2) k T,  E_co = -a sum m rho_bar,
//   E_tot = sum m (|v|^2/2 + U) = E_kin + E_th + E_co.
//   I = sum m (x - x_c)(x - x_c)^T;  a/b = sqrt(lambda_max / lambda_min);
//   D = (I_yy - I_xx)/(I_yy + I_xx);  A = sqrt((I_xx - I_yy)^2 + 4 I_xy^2)/(I_xx + I_yy);
//   R_eq = sqrt(2 <r^2>) in 2-D (uniform disc), sqrt(5/3 <r^2>) in 3-D (uniform ball).
// The liquid: the particles denser than a quarter of the liquid's density, taken as the mean
// density of the particles denser than a quarter of the densest. Not half (the continuum's
// dividing density between a liquid and its vapour): an SPH drop's outermost particles have half
// a kernel of neighbours and about half the bulk's summation density (a 14,400-particle 2-D drop
// had 2.3 % of its particles below half), while lone vapour particles have far less. Hot drops
// evaporate; particles that leave keep moving outwards and dominate the moments of all
// particles, so the shape of the drop is that of its liquid.
#pragma once

#include "core/simulation.h"

#include <nlohmann/json.hpp>

#include <array>
#include <string>
#include <vector>

namespace sphdrop {

struct Diagnostics {
  long step = 0;
  double time = 0;
  double e_kinetic = 0, e_thermal = 0, e_cohesive = 0, e_total = 0;
  std::array<double, 3> momentum{}, com{};
  std::array<double, 3> com_liquid{};  // not an energy.csv column
  double aspect_ratio = 1, deformation = 0, anisotropy = 0, radius = 0;
  double liquid_fraction = 1, aspect_ratio_liquid = 1, deformation_liquid = 0, radius_liquid = 0;
  double t_mean = 0, t_min = 0, t_max = 0;
  double rho_mean = 0, rho_max = 0;
  double h_min = 0, h_max = 0, h_mean = 0;
  std::array<double, 9> inertia{};  // row-major 3x3 (z entries 0 in 2-D)
};

template <int D>
Diagnostics measure(const Simulation<D>& sim);

/// Centre of mass, R_eq and mass of the drop without the vapour that has left it: the
/// particles within twice the liquid's R_eq of the liquid's centre (all of them, and then the
/// same values as measure()'s com and radius to the last bit, while none is farther).
struct DropMoments {
  std::array<double, 3> com{};
  double radius = 0, mass = 0;
  std::size_t particles = 0;
};
template <int D>
DropMoments drop_moments(const Particles<D>& p, const Diagnostics& d);

/// The density above which a particle counts as liquid: a quarter of the mean density of the particles
/// denser than rho_max / 4 (0 when there are none).
double liquid_density_cut(const std::vector<double>& rho, double rho_max);

/// The energies of a run under one set of names and definitions: the energy.csv columns,
/// run.json's definitions and summary, the job status (Progress::energies).
struct EnergyTerm {
  const char* name;
  const char* definition;
  double Diagnostics::*value;
};
const std::vector<EnergyTerm>& energy_terms();
/// {name: value} of every energy term.
nlohmann::json energies_json(const Diagnostics& d);

/// The energy.csv column names, in order (the row also ends with wall_s).
const std::vector<std::string>& diagnostic_columns();
/// Values in the order of diagnostic_columns(), without wall_s.
std::vector<double> diagnostic_values(const Diagnostics& d);

}  // namespace sphdrop
