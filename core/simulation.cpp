#include "core/simulation.h"

#include "core/kernels/lucy.h"
#include "core/physics/cohesion.h"
#include "core/physics/heat_conduction.h"
#include "core/physics/viscous_stress.h"

#include <omp.h>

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
    : params_(params), p_(std::move(particles)), time_(time), step_(step) {
  eos_ = VanDerWaals{params.a, params.b, params.k_B, params.dof};
  adke_ = AdaptiveKernel{params.h0, params.adke_k, params.adke_eps, params.adke_inverted};
  const std::size_t n = p_.size();
  p_.resize(n);
  for (auto& h : p_.h)
    if (!(h > 0)) h = params.adke_k * params.h0;
  v_pred_.resize(n);
  x_start_.resize(n);
  v_start_.resize(n);
  U_pred_.resize(n);
  U_start_.resize(n);
  log_pilot_.resize(n);
  bad_density_.resize(n);
}

// ---- right-hand side -------------------------------------------------------------------

template <int D>
void Simulation<D>::compute_pilot_and_smoothing_lengths() {
  using Kernel = LucyKernel<D>;
  const std::size_t n = p_.size();
  const double h0 = params_.h0, h0_sq = h0 * h0, inv_h0 = 1.0 / h0;
  const auto& x = p_.x;
  const auto& m = p_.m;
  if (list_.empty() || !list_.still_valid(x, nullptr))
    list_.build(x, p_.h, h0, params_.cohesion_range, params_.neighbor_skin);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    double sum = m[a] * Kernel::value_inv(0.0, inv_h0);  // self term
    for (const std::uint32_t* it = list_.begin(a); it != list_.end(a); ++it) {
      const double r2 = (x[a] - x[*it]).squaredNorm();
      if (r2 < h0_sq) sum += m[*it] * Kernel::value_inv(std::sqrt(r2), inv_h0);
    }
    p_.rho_pilot[a] = sum;
    log_pilot_[a] = std::log(sum);
  }
  // geometric mean over all particles: a serial sum, so the result never depends on threads
  double log_sum = 0.0;
  for (std::size_t a = 0; a < n; ++a) log_sum += log_pilot_[a];
  g_ = std::exp(log_sum / static_cast<double>(n));
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) p_.h[a] = adke_.smoothing_length(p_.rho_pilot[a], g_);
  if (!list_.still_valid(x, &p_.h))
    list_.build(x, p_.h, h0, params_.cohesion_range, params_.neighbor_skin);
}

// One pass over the neighbour list for everything of range H_ab: the SPH density (h_ab), the
// cohesive density, the cohesive force and its work (cohesion.h), and the short list of pairs
// within h_ab for the gradient and stress passes.
template <int D>
void Simulation<D>::compute_densities_and_cohesion(const std::vector<Vec>& v) {
  using Kernel = LucyKernel<D>;
  compute_pilot_and_smoothing_lengths();
  const std::size_t n = p_.size();
  const double c = params_.cohesion_range, a_vdw = eos_.a;
  const auto& x = p_.x;
  const auto& m = p_.m;
  short_index_.resize(n);
  short_factor_.resize(n);
  short_count_.resize(n);
  short_offset_.resize(n);
  const int max_threads = omp_get_max_threads();
  if (static_cast<int>(short_buffers_.size()) < max_threads) short_buffers_.resize(max_threads);
  std::size_t pairs_h = 0, pairs_H = 0;
#pragma omp parallel num_threads(max_threads) reduction(+ : pairs_h, pairs_H)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const std::size_t lo = n * t / nt, hi = n * (t + 1) / nt;
    ShortPairs& buf = short_buffers_[t];
    buf.index.clear();
    buf.factor.clear();
    for (std::size_t a = lo; a < hi; ++a) {
      const double ha = p_.h[a];
      double rho = m[a] * Kernel::value(0.0, ha);
      double rho_bar = m[a] * Kernel::value(0.0, c * ha);
      Vec acc = Vec::Zero();
      double work = 0.0;
      short_offset_[a] = buf.index.size();
      for (const std::uint32_t* it = list_.begin(a); it != list_.end(a); ++it) {
        const std::uint32_t b = *it;
        const double hab = 0.5 * (ha + p_.h[b]), Hab = c * hab;
        const Vec dx = x[a] - x[b];
        const double r2 = dx.squaredNorm();
        if (r2 >= Hab * Hab) continue;
        const double r = std::sqrt(r2), inv_H = 1.0 / Hab;
        rho_bar += m[b] * Kernel::value_inv(r, inv_H);
        const CohesivePair co = cohesive_pair(a_vdw, m[b], Kernel::gradient_factor_inv(r, inv_H));
        acc += co.force_factor * dx;
        work += co.work_factor * (v[b] - v[a]).dot(dx);
        ++pairs_H;
        if (r >= hab) continue;
        const double inv_h = c * inv_H;
        rho += m[b] * Kernel::value_inv(r, inv_h);
        buf.index.push_back(b);
        buf.factor.push_back(Kernel::gradient_factor_inv(r, inv_h));
        ++pairs_h;
      }
      short_count_[a] = static_cast<std::uint32_t>(buf.index.size() - short_offset_[a]);
      p_.rho[a] = rho;
      p_.rho_bar[a] = rho_bar;
      p_.acc[a] = acc;
      p_.dUdt[a] = work;
    }
    for (std::size_t a = lo; a < hi; ++a) {  // buffers no longer grow: pointers are stable
      short_index_[a] = buf.index.data() + short_offset_[a];
      short_factor_[a] = buf.factor.data() + short_offset_[a];
    }
  }
  pairs_h_ = pairs_h;
  pairs_H_ = pairs_H;
}

template <int D>
void Simulation<D>::compute_thermo(const std::vector<double>& U) {
  const std::size_t n = p_.size();
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    p_.T[a] = eos_.temperature(U[a], p_.rho_bar[a]);
    bad_density_[a] = !(eos_.b * p_.rho[a] < 1.0);
    p_.p[a] = eos_.repulsive_pressure(p_.rho[a], p_.T[a]);
  }
  if (eval_failure_) return;
  for (std::size_t a = 0; a < n; ++a)
    if (bad_density_[a]) {
      std::ostringstream why;
      why << "density " << p_.rho[a] << " reached the van der Waals limit 1/b = "
          << 1.0 / eos_.b;
      eval_failure_.emplace(step_ + 1, p_.id[a], why.str());
      return;
    }
}

template <int D>
void Simulation<D>::compute_gradients(const std::vector<Vec>& v) {
  const std::size_t n = p_.size();
  const auto& x = p_.x;
  const auto& m = p_.m;
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    Mat G = Mat::Zero();
    Vec gT = Vec::Zero();
    const std::uint32_t* idx = short_index_[a];
    const double* F = short_factor_[a];
    for (std::uint32_t k = 0; k < short_count_[a]; ++k) {
      const std::uint32_t b = idx[k];
      const Vec grad_w = F[k] * (x[a] - x[b]);
      G.noalias() += m[b] * (v[b] - v[a]) * grad_w.transpose();
      gT += m[b] * (p_.T[b] - p_.T[a]) * grad_w;
    }
    const double inv_rho = 1.0 / p_.rho[a];
    G *= inv_rho;
    gT *= inv_rho;
    p_.grad_v[a] = G;
    p_.grad_T[a] = gT;
    const Mat S = newtonian_stress<D>(G, p_.p[a], params_.shear_viscosity, params_.bulk_viscosity);
    p_.stress_over_rho2[a] = S * (inv_rho * inv_rho);
    p_.heat_over_rho2[a] = fourier_heat_flux<D>(gT, params_.conductivity) * (inv_rho * inv_rho);
  }
}

// The short-range rates: momentum flux of the stress, its work, heat conduction. They add to
// the cohesive acceleration and work left by compute_densities_and_cohesion.
template <int D>
void Simulation<D>::compute_rates(const std::vector<Vec>& v) {
  const std::size_t n = p_.size();
  const auto& x = p_.x;
  const auto& m = p_.m;
  const bool symmetric = params_.energy_form == EnergyForm::Symmetric;
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    Vec acc = p_.acc[a];
    double dU = p_.dUdt[a];
    const std::uint32_t* idx = short_index_[a];
    const double* F = short_factor_[a];
    for (std::uint32_t k = 0; k < short_count_[a]; ++k) {
      const std::uint32_t b = idx[k];
      const Vec grad_w = F[k] * (x[a] - x[b]);
      const Vec momentum_flux = (p_.stress_over_rho2[a] + p_.stress_over_rho2[b]) * grad_w;
      acc += m[b] * momentum_flux;
      if (symmetric) dU += 0.5 * m[b] * (v[b] - v[a]).dot(momentum_flux);
      dU -= m[b] * (p_.heat_over_rho2[a] + p_.heat_over_rho2[b]).dot(grad_w);
    }
    if (!symmetric)  // (S_a/rho_a^2) : sum_b m_b v_ba grad W = (S_a : G_a) / rho_a
      dU += p_.rho[a] * (p_.stress_over_rho2[a].array() * p_.grad_v[a].array()).sum();
    p_.acc[a] = acc;
    p_.dUdt[a] = dU;
  }
}

template <int D>
void Simulation<D>::evaluate(const std::vector<Vec>& v, const std::vector<double>& U) {
  compute_densities_and_cohesion(v);
  compute_thermo(U);
  compute_gradients(v);
  compute_rates(v);
}

// ---- set-up ------------------------------------------------------------------------------

template <int D>
void Simulation<D>::set_uniform_temperature(double T0) {
  set_temperatures(std::vector<double>(p_.size(), T0));
}

template <int D>
void Simulation<D>::set_temperatures(const std::vector<double>& T) {
  compute_densities();
  for (std::size_t a = 0; a < p_.size(); ++a) p_.U[a] = eos_.internal_energy(T[a], p_.rho_bar[a]);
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
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    p_.v[a] += half * p_.acc[a];
    p_.U[a] += half * p_.dUdt[a];
    p_.x[a] += dt * p_.v[a];
    v_pred_[a] = p_.v[a] + half * p_.acc[a];
    U_pred_[a] = p_.U[a] + half * p_.dUdt[a];
  }
  evaluate(v_pred_, U_pred_);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    p_.v[a] += half * p_.acc[a];
    p_.U[a] += half * p_.dUdt[a];
  }
  compute_thermo(p_.U);  // T and p of the final state (densities are at x_{n+1} already)
}

template <int D>
void Simulation<D>::step_midpoint() {
  const std::size_t n = p_.size();
  const double dt = params_.dt, half = 0.5 * dt;
  x_start_ = p_.x;
  v_start_ = p_.v;
  U_start_ = p_.U;
  evaluate(p_.v, p_.U);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    p_.x[a] = x_start_[a] + half * v_start_[a];
    v_pred_[a] = v_start_[a] + half * p_.acc[a];
    U_pred_[a] = U_start_[a] + half * p_.dUdt[a];
  }
  evaluate(v_pred_, U_pred_);
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) {
    p_.x[a] = x_start_[a] + dt * v_pred_[a];
    p_.v[a] = v_start_[a] + dt * p_.acc[a];
    p_.U[a] = U_start_[a] + dt * p_.dUdt[a];
  }
  compute_densities();  // densities, T and p of the final state, for diagnostics
  compute_thermo(p_.U);
}

template <int D>
void Simulation<D>::step() {
  eval_failure_.reset();
  if (params_.integrator == Integrator::Midpoint)
    step_midpoint();
  else
    step_kick_drift_kick();
  ++step_;
  time_ += params_.dt;
  if (eval_failure_) throw *eval_failure_;
  if (auto failure = check_health()) throw *failure;
}

template <int D>
std::optional<NumericalFailure> Simulation<D>::check_health() const {
  const std::size_t n = p_.size();
  const double h_floor = 1e-6 * params_.h0;
  for (std::size_t a = 0; a < n; ++a) {
    const bool finite = p_.x[a].allFinite() && p_.v[a].allFinite() && std::isfinite(p_.U[a]);
    if (finite && p_.T[a] >= 0.0 && eos_.b * p_.rho[a] < 1.0 && p_.h[a] > h_floor) continue;
    std::ostringstream why;
    if (!finite)
      why << "position, velocity or energy is not finite";
    else if (!(p_.T[a] >= 0.0))
      why << "temperature became negative (T = " << p_.T[a] << ", rho = " << p_.rho[a] << ")";
    else if (!(eos_.b * p_.rho[a] < 1.0))
      why << "density " << p_.rho[a] << " reached the van der Waals limit 1/b = " << 1.0 / eos_.b;
    else
      why << "smoothing length collapsed (h = " << p_.h[a] << ")";
    return NumericalFailure(step_, p_.id[a], why.str());
  }
  return std::nullopt;
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace sphdrop
