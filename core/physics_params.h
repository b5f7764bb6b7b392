// The constants of the model a Simulation needs: fluid, kernel, time stepping. The run
// configuration (core/config) fills them from the schema table, where every default lives.
#pragma once

#include "core/eos/equation_of_state.h"

#include <string>

namespace sphdrop {

/// The range of the cohesive kernel: H_ab = c h_ab (the paper, c = 2), or one fixed length H
/// for every pair (`kernel.cohesion_length`): then only the repulsive kernel h adapts.
struct CohesiveRange {
  double c = 2.0;       // H/h
  double length = 0.0;  // > 0: fixed H
  bool fixed() const { return length > 0.0; }
  double of_pair(double hab) const { return fixed() ? length : c * hab; }
  double of_particle(double h) const { return fixed() ? length : c * h; }
};

enum class EnergyForm { Symmetric, Asymmetric };
enum class Integrator { KickDriftKick, Midpoint };
/// Viscosity and conduction as the divergence of per-particle gradients (two passes, the
/// paper) or as pair terms of their own (one pass: Espanol & Revenga 2003, Cleary & Monaghan 1999).
enum class SecondDerivatives { TwoPass, OnePass };

struct PhysicsParams {
  int dimension = 2;
  EquationOfState eos = VanDerWaals{};
  double shear_viscosity = 1.0, bulk_viscosity = 0.1, conductivity = 5.0;
  std::string kernel = "lucy";   // one of kernel_names() (core/kernels/kernels.h)
  double h0 = 2.25;              // pilot smoothing length D * spacing
  double adke_k = 1.0, adke_eps = 0.0;
  bool adke_inverted = false;    // lambda = k (rho_hat/g)^(+eps) instead of ^(-eps)
  bool adke_grad_h = false;      // the dh/dx terms (core/physics/grad_h.h)
  double cohesion_range = 2.0;   // H/h
  double cohesion_length = 0.0;  // absolute H for every pair; 0: H_ab = cohesion_range h_ab
  double neighbor_skin = 0.225;  // absolute length
  EnergyForm energy_form = EnergyForm::Symmetric;
  SecondDerivatives second_derivatives = SecondDerivatives::TwoPass;
  Integrator integrator = Integrator::KickDriftKick;
  double dt = 0.005;

  CohesiveRange cohesive_range() const { return {cohesion_range, cohesion_length}; }
};

/// The van der Waals constants of `params` (throws std::bad_variant_access for another EOS).
inline VanDerWaals& van_der_waals(PhysicsParams& params) {
  return std::get<VanDerWaals>(params.eos);
}
inline const VanDerWaals& van_der_waals(const PhysicsParams& params) {
  return std::get<VanDerWaals>(params.eos);
}

}  // namespace sphdrop
