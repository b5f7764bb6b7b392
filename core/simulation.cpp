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
  U_pred_.resize(n);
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
  const double self_w = Kernel::value_inv(0.0, inv_h0);
  pairs_.accumulate<1>(
      n,
      [&](int t, int nt, double* out) {
        const ThreadRange range = list_.balanced_range(t, nt);
        for (std::size_t a = range.lo; a < range.hi; ++a)
          for (const std::uint32_t* it = list_.begin(a); it != list_.end(a); ++it) {
            const std::uint32_t b = *it;
            const double r2 = (x[a] - x[b]).squaredNorm();
            if (r2 >= h0_sq) continue;
            const double w = Kernel::value_inv(std::sqrt(r2), inv_h0);
            out[a] += m[b] * w;
            out[b] += m[a] * w;
          }
      },
      [&](std::size_t a, const double* sum) {
        p_.rho_pilot[a] = m[a] * self_w + sum[0];  // self term
      });
  // geometric mean over all particles (a serial sum: the same for every thread count)
  double log_sum = 0.0;
  for (std::size_t a = 0; a < n; ++a) log_sum += std::log(p_.rho_pilot[a]);
  g_ = std::exp(log_sum / static_cast<double>(n));
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) p_.h[a] = adke_.smoothing_length(p_.rho_pilot[a], g_);
  if (!list_.still_valid(x, &p_.h))
    list_.build(x, p_.h, h0, params_.cohesion_range, params_.neighbor_skin);
}

// One pass over the neighbour list for everything of range H_ab: the SPH density (range h_ab),
// the cohesive density (H_ab), the cohesive force and its work (cohesion.h), and the list of
// pairs within h_ab for the gradient and stress passes.
template <int D>
void Simulation<D>::compute_densities_and_cohesion(const std::vector<Vec>& v,
                                                   const std::vector<double>* U) {
  using Kernel = LucyKernel<D>;
  compute_pilot_and_smoothing_lengths();
  const std::size_t n = p_.size();
  const double c = params_.cohesion_range, a_vdw = eos_.a;
  const auto& x = p_.x;
  const auto& m = p_.m;
  const auto& h = p_.h;
  constexpr int W = D + 3;  // slots: rho, rho_bar, cohesive work, cohesive acceleration (D)
  const int max_threads = omp_get_max_threads();
  if (static_cast<int>(short_pairs_.size()) < max_threads) short_pairs_.resize(max_threads);
  std::size_t pairs_H = 0;
  pairs_.accumulate<W>(n, [&](int t, int nt, double* out) {
    std::vector<ShortPair>& shorts = short_pairs_[t].value;
    shorts.clear();
    std::size_t within_H = 0;
    const ThreadRange range = list_.balanced_range(t, nt);
    for (std::size_t a = range.lo; a < range.hi; ++a) {
      double* oa = out + a * W;
      for (const std::uint32_t* it = list_.begin(a); it != list_.end(a); ++it) {
        const std::uint32_t b = *it;
        const double hab = 0.5 * (h[a] + h[b]), Hab = c * hab;
        const Vec dx = x[a] - x[b];
        const double r2 = dx.squaredNorm();
        if (r2 >= Hab * Hab) continue;
        ++within_H;
        double* ob = out + b * W;
        const double r = std::sqrt(r2), inv_H = 1.0 / Hab;
        const auto [wH, FH] = Kernel::value_and_factor_inv(r, inv_H);
        oa[1] += m[b] * wH;
        ob[1] += m[a] * wH;
        // cohesive force 2a m_b F_H dx on a and its reaction on b; work a m F_H v_ba.dx on both
        const CohesivePair on_a = cohesive_pair(a_vdw, m[b], FH);
        const CohesivePair on_b = cohesive_pair(a_vdw, m[a], FH);
        const double v_dx = (v[b] - v[a]).dot(dx);
        oa[2] += on_a.work_factor * v_dx;
        ob[2] += on_b.work_factor * v_dx;
        for (int d = 0; d < D; ++d) {
          oa[3 + d] += on_a.force_factor * dx[d];
          ob[3 + d] -= on_b.force_factor * dx[d];
        }
        if (r >= hab) continue;
        const auto [w, F] = Kernel::value_and_factor_inv(r, c * inv_H);  // 1/h_ab = c/H_ab
        oa[0] += m[b] * w;
        ob[0] += m[a] * w;
        shorts.push_back({static_cast<std::uint32_t>(a), b, F});
      }
    }
    trim_capacity(shorts);
#pragma omp atomic
    pairs_H += within_H;
  }, [&](std::size_t a, const double* s) {
    p_.rho[a] = m[a] * Kernel::value(0.0, h[a]) + s[0];  // self terms
    p_.rho_bar[a] = m[a] * Kernel::value(0.0, c * h[a]) + s[1];
    p_.dUdt[a] = s[2];
    for (int d = 0; d < D; ++d) p_.acc[a][d] = s[3 + d];
    if (U) update_thermo(a, *U);
  });
  std::size_t pairs_h = 0;
  for (int t = 0; t < max_threads; ++t) pairs_h += short_pairs_[t].value.size();
  pairs_h_ = pairs_h;
  pairs_H_ = pairs_H;
}

template <int D>
void Simulation<D>::update_thermo(std::size_t a, const std::vector<double>& U) {
  p_.T[a] = eos_.temperature(U[a], p_.rho_bar[a]);
  bad_density_[a] = !(eos_.b * p_.rho[a] < 1.0);
  p_.p[a] = eos_.repulsive_pressure(p_.rho[a], p_.T[a]);
}

template <int D>
void Simulation<D>::record_density_failure() {
  if (eval_failure_) return;
  for (std::size_t a = 0; a < p_.size(); ++a)
    if (bad_density_[a]) {
      std::ostringstream why;
      why << "density " << p_.rho[a] << " reached the van der Waals limit 1/b = "
          << 1.0 / eos_.b;
      eval_failure_.emplace(in_step_ ? step_ + 1 : step_, p_.id[a], why.str());
      return;
    }
}

template <int D>
void Simulation<D>::compute_thermo(const std::vector<double>& U) {
  const std::size_t n = p_.size();
#pragma omp parallel for schedule(static)
  for (std::size_t a = 0; a < n; ++a) update_thermo(a, U);
  record_density_failure();
}

template <int D>
void Simulation<D>::compute_gradients(const std::vector<Vec>& v) {
  const std::size_t n = p_.size();
  const auto& x = p_.x;
  const auto& m = p_.m;
  const auto& T = p_.T;
  constexpr int W = D * D + D;  // slots: G (row-major), grad T
  pairs_.accumulate<W>(n, [&](int t, int, double* out) {
    for (const ShortPair& sp : short_pairs_[t].value) {
      const std::uint32_t a = sp.a, b = sp.b;
      const Vec grad_w = sp.factor * (x[a] - x[b]);  // grad_a W_ab = -grad_b W_ba
      const Vec v_ba = v[b] - v[a];
      const double T_ba = T[b] - T[a];
      double* oa = out + a * W;
      double* ob = out + b * W;
      for (int i = 0; i < D; ++i) {
        for (int j = 0; j < D; ++j) {
          const double X = v_ba[i] * grad_w[j];
          oa[i * D + j] += m[b] * X;
          ob[i * D + j] += m[a] * X;
        }
        oa[D * D + i] += m[b] * T_ba * grad_w[i];
        ob[D * D + i] += m[a] * T_ba * grad_w[i];
      }
    }
  }, [&](std::size_t a, const double* s) {
    const double inv_rho = 1.0 / p_.rho[a];
    Mat G;
    Vec gT;
    for (int i = 0; i < D; ++i) {
      for (int j = 0; j < D; ++j) G(i, j) = s[i * D + j] * inv_rho;
      gT[i] = s[D * D + i] * inv_rho;
    }
    p_.grad_v[a] = G;
    const Mat S = newtonian_stress<D>(G, p_.p[a], params_.shear_viscosity, params_.bulk_viscosity);
    p_.stress_over_rho2[a] = S * (inv_rho * inv_rho);
    p_.heat_over_rho2[a] = fourier_heat_flux<D>(gT, params_.conductivity) * (inv_rho * inv_rho);
  });
}

// The short-range rates: momentum flux of the stress, its work and heat conduction, added to
// the cohesive acceleration and work of compute_densities_and_cohesion.
template <int D>
void Simulation<D>::compute_rates(const std::vector<Vec>& v) {
  const std::size_t n = p_.size();
  const auto& x = p_.x;
  const auto& m = p_.m;
  const bool symmetric = params_.energy_form == EnergyForm::Symmetric;
  constexpr int W = D + 1;  // slots: acceleration (D), dU/dt
  pairs_.accumulate<W>(n, [&](int t, int, double* out) {
    for (const ShortPair& sp : short_pairs_[t].value) {
      const std::uint32_t a = sp.a, b = sp.b;
      const Vec grad_w = sp.factor * (x[a] - x[b]);
      // (S_a/rho_a^2 + S_b/rho_b^2) grad_a W_ab: m_b times it on a, minus m_a times it on b
      const Vec flux = (p_.stress_over_rho2[a] + p_.stress_over_rho2[b]) * grad_w;
      const double heat = (p_.heat_over_rho2[a] + p_.heat_over_rho2[b]).dot(grad_w);
      double* oa = out + a * W;
      double* ob = out + b * W;
      for (int d = 0; d < D; ++d) {
        oa[d] += m[b] * flux[d];
        ob[d] -= m[a] * flux[d];
      }
      // the stress work is symmetric in (a, b), the heat flow antisymmetric
      const double work = symmetric ? 0.5 * (v[b] - v[a]).dot(flux) : 0.0;
      oa[D] += m[b] * (work - heat);
      ob[D] += m[a] * (work + heat);
    }
  }, [&](std::size_t a, const double* s) {
    for (int d = 0; d < D; ++d) p_.acc[a][d] += s[d];
    p_.dUdt[a] += s[D];
    if (!symmetric)  // (S_a/rho_a^2) : sum_b m_b v_ba grad W = (S_a : G_a) / rho_a
      p_.dUdt[a] += p_.rho[a] * (p_.stress_over_rho2[a].array() * p_.grad_v[a].array()).sum();
  });
}

template <int D>
void Simulation<D>::evaluate(const std::vector<Vec>& v, const std::vector<double>& U) {
  compute_densities_and_cohesion(v, &U);  // with T and p
  record_density_failure();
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

template <int D>
double Simulation<D>::pair_virial(const std::vector<unsigned char>& in_region) const {
  using Kernel = LucyKernel<D>;
  const double c = params_.cohesion_range;
  double virial = 0.0;
  for (std::size_t a = 0; a < p_.size(); ++a)
    for (const std::uint32_t* it = list_.begin(a); it != list_.end(a); ++it) {
      const std::uint32_t b = *it;
      const int weight = in_region[a] + in_region[b];
      if (!weight) continue;
      const double hab = 0.5 * (p_.h[a] + p_.h[b]), Hab = c * hab;
      const Vec dx = p_.x[a] - p_.x[b];
      const double r = dx.norm();
      if (r >= Hab) continue;
      Vec force = 2.0 * eos_.a * Kernel::gradient_factor(r, Hab) * dx;  // per m_a m_b
      if (r < hab)
        force += (p_.stress_over_rho2[a] + p_.stress_over_rho2[b]) *
                 (Kernel::gradient_factor(r, hab) * dx);
      virial += weight * p_.m[a] * p_.m[b] * dx.dot(force);
    }
  return virial;
}

template class Simulation<2>;
template class Simulation<3>;

}  // namespace sphdrop
