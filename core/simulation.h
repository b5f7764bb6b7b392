// One SPH run of a van der Waals fluid with adaptive kernels (Sigalotti, Daza & Donoso,
// Condens. Matter Phys. 9 (2006) 359; equations reconstructed in docs/physics.md). All per-run
// state lives here: several simulations can run side by side in one process.
//
// The physics of a right-hand-side evaluation is in RightHandSide (right_hand_side.h: pair
// terms of core/physics/ with the chosen kernel and equation of state); this class holds the
// particles, the clock and the time integrators, and checks the state's health.
#pragma once

#include "core/particles.h"
#include "core/physics_params.h"
#include "core/right_hand_side.h"

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace sphdrop {

/// A numerical blow-up: which particle, at which step, and why.
class NumericalFailure : public std::runtime_error {
 public:
  NumericalFailure(long step, long long particle_id, const std::string& reason);
  long step;
  long long particle_id;
  std::string reason;
};

template <int D>
class Simulation {
 public:
  using Vec = typename Particles<D>::Vec;
  using Mat = typename Particles<D>::Mat;

  Simulation(const PhysicsParams& params, Particles<D> particles, double time = 0.0,
             long step = 0);
  Simulation(Simulation&&) noexcept = default;
  Simulation& operator=(Simulation&&) noexcept = default;

  /// Sets U_a = (xi/2) k T0 - a rho_bar_a with rho_bar from the first evaluation, then
  /// evaluates the rates (paper sec. 3.1 initial state).
  void set_uniform_temperature(double T0);
  /// Keeps each particle's T: U_a = (xi/2) k T_a - a rho_bar_a at the current positions (C15).
  void set_temperatures(const std::vector<double>& T);
  /// Evaluates densities and rates at the current state (after positions were changed).
  void refresh();

  /// Builds the neighbour list afresh, as a Simulation made from a checkpoint of this state
  /// would: call it where a checkpoint is written, so that a run resumed from there and this
  /// one continue bit-identically on any thread count.
  void rebuild_neighbor_list() { rhs_->rebuild_neighbor_list(p_); }

  /// Advances one time step. Throws NumericalFailure on a blow-up.
  void step();

  const Particles<D>& particles() const { return p_; }
  Particles<D>& mutable_particles() { return p_; }
  const PhysicsParams& params() const { return params_; }
  const EquationOfState& eos() const { return params_.eos; }
  double time() const { return time_; }
  long step_count() const { return step_; }
  void set_clock(double time, long step) { time_ = time, step_ = step; }
  double geometric_mean_pilot() const { return rhs_->geometric_mean_pilot(); }
  long neighbor_builds() const { return rhs_->neighbor_builds(); }
  std::size_t neighbor_pairs() const { return rhs_->neighbor_pairs(); }
  /// Pair evaluations of the last right-hand side (pairs within h_ab and within H_ab).
  std::size_t pairs_within_h() const { return rhs_->pairs_within_h(); }
  std::size_t pairs_within_H() const { return rhs_->pairs_within_H(); }

  /// Virial of the pair forces over a region: sum over a with in_region[a] of
  /// sum_b r_ab . F_ab, with F_ab the force of b on a (stress and cohesion). With the kinetic
  /// term it gives the region's pressure P = (sum m|v|^2 + virial/2) / (d V). Needs a current
  /// evaluation (after refresh() or step()).
  double pair_virial(const std::vector<unsigned char>& in_region) const;

  /// The first problem in the current state (non-finite values, negative T, rho at the EOS's
  /// density limit, collapsed h), as a NumericalFailure ready to throw; empty when healthy.
  std::optional<NumericalFailure> check_health() const;

 private:
  /// The rates at x with v and U; with a kick, each particle then takes the closing half kick
  /// and gets T and p at its new U (RightHandSide::ClosingKick).
  void evaluate(const std::vector<Vec>& v, const std::vector<double>& U,
                const ClosingKick* kick = nullptr);
  void compute_densities() { rhs_->densities(p_, p_.v, nullptr); }
  void compute_thermo(const std::vector<double>& U);
  void record_density_failure();
  double density_limit() const;
  void step_kick_drift_kick();
  void step_midpoint();

  PhysicsParams params_;
  Particles<D> p_;
  std::unique_ptr<RightHandSide<D>> rhs_;
  double time_ = 0.0;
  long step_ = 0;
  std::optional<NumericalFailure> eval_failure_;
  bool in_step_ = false;  // failures found while stepping belong to step_ + 1
  // scratch, allocated once
  std::vector<Vec> v_pred_, x_start_, v_start_;
  std::vector<double> U_pred_, U_start_;
};

extern template class Simulation<2>;
extern template class Simulation<3>;

}  // namespace sphdrop
