#include "core/simulation.h"

#include "core/parallel.h"

#include <cmath>
#include <sstream>

namespace sphdrop {

NumericalFailure::NumericalFailure(long step_, long long particle_id_, const std::string& reason_)
    : std::runtime_error("numerical failure at step " + std::to_string(step_) + ", particle " +
                         std::to_string(particle_id_) + ": " + reason_),
      step(step_),
      particle_id(particle_id_),
      reason(reason_) {}

template <int D>
Simulation<D>::Simulation(const PhysicsParams& params, Particles<D> particles, double time,
                          long step)
    : params_(params),
      p_(std::move(particles)),
      rhs_(make_right_hand_side<D>(params)),
      time_(time),
      step_(step) {
  const std::size_t n = p_.size();
  p_.resize(n);
  for (auto& h : p_.h)
    if (!(h > 0)) h = params.adke_k * params.h0;
  v_pred_.resize(n);
  U_pred_.resize(n);
}

template <int D>
double Simulation<D>::density_limit() const {
  return std::visit([](const auto& eos) { return eos.density_limit(); }, params_.eos);
}

// ---- right-hand side -------------------------------------------------------------------

template <int D>
void Simulation<D>::record_density_failure() {
  if (eval_failure_) return;
  const auto& bad = rhs_->bad_density();
  for (std::size_t a = 0; a < bad.size(); ++a)
    if (bad[a]) {
      std::ostringstream why;
      why << "density " << p_.rho[a] << " reached the limit " << density_limit() << " of the "
          << name_of(params_.eos) << " equation of state";
      eval_failure_.emplace(in_step_ ? step_ + 1 : step_, p_.id[a], why.str());
      return;
    }
}

template <int D>
void Simulation<D>::compute_thermo(const std::vector<double>& U) {
  rhs_->thermo(p_, U);
  record_density_failure();
}

template <int D>
void Simulation<D>::evaluate(const std::vector<Vec>& v, const std::vector<double>& U,
                             const ClosingKick* kick) {
  rhs_->densities(p_, v, &U);  // with T and p
  record_density_failure();
  rhs_->stress_and_heat(p_, v, kick);
  if (kick) record_density_failure();  // of T and p at the kicked U
}

// ---- set-up ------------------------------------------------------------------------------

template <int D>
void Simulation<D>::set_uniform_temperature(double T0) {
  set_temperatures(std::vector<double>(p_.size(), T0));
}

template <int D>
void Simulation<D>::set_temperatures(const std::vector<double>& T) {
  compute_densities();
  std::visit(
      [&](const auto& eos) {
        for (std::size_t a = 0; a < p_.size(); ++a)
          p_.U[a] = eos.internal_energy(T[a], p_.rho_bar[a]);
      },
      params_.eos);
  refresh();
}

template <int D>
void Simulation<D>::refresh() {
  eval_failure_.reset();
  evaluate(p_.v, p_.U);
  if (eval_failure_) throw *eval_failure_;
}

// ---- time stepping -----------------------------------------------------------------------

template <int D>
void Simulation<D>::step_kick_drift_kick() {
  const std::size_t n = p_.size();
  const double dt = params_.dt, half = 0.5 * dt;
  for_each_item(n, LoopCost::few_operations, [&](std::size_t a) {
    p_.v[a] += half * p_.acc[a];
    p_.U[a] += half * p_.dUdt[a];
    p_.x[a] += dt * p_.v[a];
    v_pred_[a] = p_.v[a] + half * p_.acc[a];
    U_pred_[a] = p_.U[a] + half * p_.dUdt[a];
  });
  // the second half kick, and T and p of the final state (the densities are at x_{n+1}
  // already), particle by particle in the rates pass's parallel finish
  const ClosingKick kick{half};
  evaluate(v_pred_, U_pred_, &kick);
}

template <int D>
void Simulation<D>::step_midpoint() {
  const std::size_t n = p_.size();
  const double dt = params_.dt, half = 0.5 * dt;
  x_start_ = p_.x;
  v_start_ = p_.v;
  U_start_ = p_.U;
  evaluate(p_.v, p_.U);
  for_each_item(n, LoopCost::few_operations, [&](std::size_t a) {
    p_.x[a] = x_start_[a] + half * v_start_[a];
    v_pred_[a] = v_start_[a] + half * p_.acc[a];
    U_pred_[a] = U_start_[a] + half * p_.dUdt[a];
  });
  evaluate(v_pred_, U_pred_);
  for_each_item(n, LoopCost::few_operations, [&](std::size_t a) {
    p_.x[a] = x_start_[a] + dt * v_pred_[a];
    p_.v[a] = v_start_[a] + dt * p_.acc[a];
    p_.U[a] = U_start_[a] + dt * p_.dUdt[a];
  });
  compute_densities();  // densities, T and p of the final state, for diagnostics
  compute_thermo(p_.U);
}

template <int D>
void Simulation<D>::step() {
  eval_failure_.reset();
  in_step_ = true;
  if (params_.integrator == Integrator::Midpoint)
    step_midpoint();
  else
    step_kick_drift_kick();
  in_step_ = false;
  ++step_;
  time_ += params_.dt;
  if (eval_failure_) throw *eval_failure_;
  if (auto failure = check_health()) throw *failure;
}

template <int D>
std::optional<NumericalFailure> Simulation<D>::check_health() const {
  const std::size_t n = p_.size();
  const double h_floor = 1e-6 * params_.h0, rho_limit = density_limit();
  // branch-free, so that the screen of every particle vectorises: 0 x is 0 for a finite x and
  // NaN for an infinite or NaN one, so the sum is 0 exactly when all are finite
  auto finite = [&](std::size_t a) {
    double zero = 0.0 * p_.U[a];
    for (int d = 0; d < D; ++d) zero += 0.0 * p_.x[a][d] + 0.0 * p_.v[a][d];
    return zero == 0.0;
  };
  auto healthy = [&](std::size_t a) {
    return finite(a) & (p_.T[a] >= 0.0) & (p_.rho[a] < rho_limit) & (p_.h[a] > h_floor);
  };
  bool all_healthy = true;
  for (std::size_t a = 0; a < n; ++a) all_healthy &= healthy(a);
  if (all_healthy) return std::nullopt;
  for (std::size_t a = 0; a < n; ++a) {  // the first one that is not, and why
    if (healthy(a)) continue;
    std::ostringstream why;
    if (!finite(a))
      why << "position, velocity or energy is not finite";
    else if (!(p_.T[a] >= 0.0))
      why << "temperature became negative (T = " << p_.T[a] << ", rho = " << p_.rho[a] << ")";
    else if (!(p_.rho[a] < rho_limit))
      why << "density " << p_.rho[a] << " reached the limit " << rho_limit << " of the "
          << name_of(params_.eos) << " equation of state";
    else
      why << "smoothing length collapsed (h = " << p_.h[a] << ")";
    return NumericalFailure(step_, p_.id[a], why.str());
  }
  return std::nullopt;
}

template <int D>
double Simulation<D>::pair_virial(const std::vector<unsigned char>& in_region) const {
  return rhs_->pair_virial(p_, in_region);
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace sphdrop
