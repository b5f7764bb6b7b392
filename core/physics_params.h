// The constants of the model a Simulation needs: fluid, kernel, time stepping. The run
// configuration (core/config) fills them from the schema table, where every default lives.
#pragma once

#include "core/eos/equation_of_state.h"

#include <string>

namespace sphdrop {

enum class EnergyForm { Symmetric, Asymmetric };
enum class Integrator { KickDriftKick, Midpoint };

struct PhysicsParams {
  int dimension = 2;
  EquationOfState eos = VanDerWaals{};
  double shear_viscosity = 1.0, bulk_viscosity = 0.1, conductivity = 5.0;
  std::string kernel = "lucy";   // one of kernel_names() (core/kernels/kernels.h)
  double h0 = 2.25;              // pilot smoothing length D * spacing
  double adke_k = 1.0, adke_eps = 0.0;
  bool adke_inverted = false;    // lambda = k (rho_hat/g)^(+eps) instead of ^(-eps)
  double cohesion_range = 2.0;   // H/h
  double neighbor_skin = 0.225;  // absolute length
  EnergyForm energy_form = EnergyForm::Symmetric;
  Integrator integrator = Integrator::KickDriftKick;
  double dt = 0.005;
};

/// The van der Waals constants of `params` (throws std::bad_variant_access for another EOS).
inline VanDerWaals& van_der_waals(PhysicsParams& params) {
  return std::get<VanDerWaals>(params.eos);
}
inline const VanDerWaals& van_der_waals(const PhysicsParams& params) {
  return std::get<VanDerWaals>(params.eos);
}

}  // namespace sphdrop
