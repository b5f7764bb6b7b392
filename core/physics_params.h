// The constants of the model a Simulation needs: fluid, kernel, time stepping. The run
// configuration (core/config) fills them from the schema table, where every default lives:
// these structs hold no defaults of their own (default_physics_params() gives the schema's).
#pragma once

#include "core/eos/equation_of_state.h"

#include <string>

namespace sphdrop {

/// The range of the cohesive kernel: H_ab = c h_ab (the paper, c = 2), or one fixed length H
/// for every pair (`kernel.cohesion_length`): then only the repulsive kernel h adapts.
struct CohesiveRange {
  double c{};       // H/h
  double length{};  // > 0: fixed H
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
  int dimension{};
  EquationOfState eos;
  double shear_viscosity{}, bulk_viscosity{}, conductivity{};
  std::string kernel;            // one of kernel_names() (core/kernels/kernels.h)
  double h0{};                   // pilot smoothing length D * spacing
  double adke_k{}, adke_eps{};
  bool adke_inverted{};          // lambda = k (rho_hat/g)^(+eps) instead of ^(-eps)
  bool adke_grad_h{};            // the dh/dx terms (core/physics/grad_h.h)
  double cohesion_range{};       // H/h
  double cohesion_length{};      // absolute H for every pair; 0: H_ab = cohesion_range h_ab
  double neighbor_skin{};        // absolute length
  bool coded_neighbor_list{};    // kernel.neighbor_list: coded (core/neighbors/neighbor_list.h)
  bool marked_pair_records{};    // kernel.pair_records: marked (core/pair_loop.h)
  EnergyForm energy_form{};
  SecondDerivatives second_derivatives{};
  Integrator integrator{};
  double dt{};

  CohesiveRange cohesive_range() const { return {cohesion_range, cohesion_length}; }
};

/// The schema's defaults (the paper's formation run), from core/config.
PhysicsParams default_physics_params();

/// The van der Waals constants of `params` (throws std::bad_variant_access for another EOS).
inline VanDerWaals& van_der_waals(PhysicsParams& params) {
  return std::get<VanDerWaals>(params.eos);
}
inline const VanDerWaals& van_der_waals(const PhysicsParams& params) {
  return std::get<VanDerWaals>(params.eos);
}

}  // namespace sphdrop
