#include "core/right_hand_side.h"

#include "core/kernels/kernels.h"
#include "core/lane_pair_pass.h"
#include "core/physics/adke.h"
#include "core/physics/cohesion.h"
#include "core/physics/grad_h.h"
#include "core/physics/gradients.h"
#include "core/physics/heat_conduction.h"
#include "core/physics/pair_viscosity.h"
#include "core/physics/pilot_density.h"
#include "core/physics/pressure.h"
#include "core/physics/summation_density.h"
#include "core/physics/viscous_stress.h"

#include <cmath>

namespace sphdrop {

namespace {

template <int D, class Kernel, class Eos>
class PairPhysics final : public RightHandSide<D> {
 public:
  using Base = RightHandSide<D>;
  using typename Base::Mat;
  using typename Base::Vec;

  PairPhysics(const PhysicsParams& params, const Eos& eos)
      : Base(params), eos_(eos), density_limit_(eos.density_limit()) {
    adke_ = AdaptiveKernel{params.h0, params.adke_k, params.adke_eps, params.adke_inverted};
  }

  void densities(Particles<D>& p, const std::vector<Vec>& v,
                 const std::vector<double>* U) override {
    const bool grad_h = grad_h_active();
    pilot_and_smoothing_lengths(p, v, grad_h);
    if (U) size_thermo_outputs(p.size());
    if (cohesive_range_sensitive())
      density_pass<true>(p, v, U);
    else
      density_pass<false>(p, v, U);
  }

  void thermo(Particles<D>& p, const std::vector<double>& U) override {
    const std::size_t n = p.size();
    size_thermo_outputs(n);
    for_each_item(n, LoopCost::few_operations, [&](std::size_t a) { update_thermo(p, a, U); });
  }

  void stress_and_heat(Particles<D>& p, const std::vector<Vec>& v,
                       const ClosingKick* kick) override {
    kick_ = kick;
    const bool grad_h = grad_h_active();
    if (this->params_.second_derivatives == SecondDerivatives::OnePass) {
      if (grad_h) {
        one_pass<true>(p, v);
        grad_h_force(p);  // a pass of its own: one_pass's finish gives Lambda
      } else {
        one_pass<false>(p, v);
      }
    } else if (grad_h) {
      gradients<true>(p, v);
      rates<true>(p, v);  // with the dh/dx force in the same parallel region
    } else {
      gradients<false>(p, v);
      rates<false>(p, v);
    }
    kick_ = nullptr;
  }

  double pair_virial(const Particles<D>& p,
                     const std::vector<unsigned char>& in_region) const override {
    const CohesiveRange range_H = this->params_.cohesive_range();
    const CohesiveForce<D> cohesion{eos_.attraction(), p.v.data()};
    const StressMomentumFlux<D> stress{p.v.data(), p.stress_over_rho2.data(), true};
    const bool one_pass = this->params_.second_derivatives == SecondDerivatives::OnePass;
    const PairViscosity<D> viscosity{p.v.data(), p.rho.data(),
                                     PairViscosityCoefficients::of(
                                         D, this->params_.shear_viscosity,
                                         this->params_.bulk_viscosity)};
    double virial = 0.0;
    PairSample<D> s;
    std::vector<std::uint32_t> neighbors;
    for (std::size_t a = 0; a < p.size(); ++a) {
      const std::size_t count = this->list_.count(a);
      neighbors.resize(count);
      const std::uint32_t* listed = this->list_.neighbors(a, neighbors.data());
      for (std::size_t k = 0; k < count; ++k) {
        const std::uint32_t b = listed[k];
        const int weight = in_region[a] + in_region[b];
        if (!weight) continue;
        const double hab = 0.5 * (p.h[a] + p.h[b]), Hab = range_H.of_pair(hab);
        s.a = static_cast<std::uint32_t>(a);
        s.b = b;
        s.ma = p.m[a];
        s.mb = p.m[b];
        s.dx = p.x[a] - p.x[b];
        s.r = s.dx.norm();
        Vec force = Vec::Zero();
        if (s.r < Hab) {
          s.F = Kernel::gradient_factor(s.r, Hab);
          force += cohesion.force_on_a(s);
        }
        if (s.r < hab) {
          s.F = Kernel::gradient_factor(s.r, hab);
          force += stress.force_on_a(s);  // in one_pass the pressure's: S = -p I
          if (one_pass) force += viscosity.force_on_a(s);
        }
        virial += weight * s.dx.dot(force);
      }
    }
    return virial;
  }

 private:
  /// grad-h terms only where h adapts.
  bool grad_h_active() const { return this->params_.adke_grad_h && adke_.eps != 0.0; }
  /// Whether the density pass has the cohesive range's dh terms (grad_h with H = c h_ab).
  bool cohesive_range_sensitive() const {
    return grad_h_active() && !this->params_.cohesive_range().fixed();
  }
  /// Whether update_thermo keeps P = p/rho^2: the pressure terms of one_pass and grad_h use it.
  bool keeps_P() const {
    return grad_h_active() || this->params_.second_derivatives == SecondDerivatives::OnePass;
  }

  void pilot_and_smoothing_lengths(Particles<D>& p, const std::vector<Vec>& v, bool grad_h) {
    const std::size_t n = p.size();
    const double h0 = this->params_.h0;
    const CohesiveRange range_H = this->params_.cohesive_range();
    auto& list = this->list_;
    if (list.empty() || !list.still_valid(p.x, nullptr)) this->rebuild_neighbor_list(p);
    const double self_w = Kernel::value_inv(0.0, 1.0 / h0);
    const PilotDensity<D> pilot{p.m.data()};
    lane_arrays_.set_positions_and_masses(p.x, p.m);  // h after the pilot pass
    const PairGeometry<D> geometry{p.x, p.h, h0, range_H, p.m, &lane_arrays_};
    if (grad_h) {
      relative_pilot_rate_.resize(n);
      const PilotDensityRate<D> rate{v.data()};
      using Out = PassOutputs<PilotDensitySum, PilotDensityRateSum>;
      lane_pilot_pass<Kernel, Out>(
          this->pairs_, list, geometry, &pilot_chunks_,
          [&](std::size_t a, const Out& s) {
            p.rho_pilot[a] = pilot.total(a, self_w, s);
            const double rho_hat_dot = static_cast<const PilotDensityRateSum&>(s).rho_hat_dot;
            relative_pilot_rate_[a] = rho_hat_dot / p.rho_pilot[a];  // here, in parallel
          },
          pilot, rate);
    } else {
      lane_pilot_pass<Kernel, PassOutputs<PilotDensitySum>>(
          this->pairs_, list, geometry, nullptr,
          [&](std::size_t a, const PilotDensitySum& s) {
            p.rho_pilot[a] = pilot.total(a, self_w, s);
          },
          pilot);
    }
    // the logs of the pilot densities four at a time (libmvec: a third of the time of std::log),
    // and their mean, log g (a serial sum: the same for every thread count)
    const std::size_t blocks = (n + 3) / 4;
    log_rho_pilot_.resize(4 * blocks);
    double log_sum = 0.0;
    for (std::size_t k = 0; k < blocks; ++k) {
      log(detail::load_lanes(p.rho_pilot.data(), 4 * k, n)).store(&log_rho_pilot_[4 * k]);
      for (std::size_t a = 4 * k; a < std::min(n, 4 * k + 4); ++a) log_sum += log_rho_pilot_[a];
    }
    const double log_g = log_sum / static_cast<double>(n);
    this->g_ = std::exp(log_g);
    // dh_a/dt = s h_a (rho_hat_dot_a / rho_hat_a - <rho_hat_dot / rho_hat>) where grad_h
    double mean_rate = 0.0;  // serial, as g
    const bool range_work = cohesive_range_sensitive();  // CohesiveRangeWork's weights
    if (grad_h) {
      for (std::size_t a = 0; a < n; ++a) mean_rate += relative_pilot_rate_[a];
      mean_rate /= static_cast<double>(n);
      h_dot_.resize(n);
      if (range_work) cohesive_work_weight_.resize(n);
    }
    // h = k h0 (rho_hat / g)^s four at a time (libmvec's exp: a tenth of the time of std::pow)
    for_each_item(blocks, LoopCost::few_operations, [&](std::size_t k) {
      const Lanes h = adke_.smoothing_length_from_logs(Lanes::load(&log_rho_pilot_[4 * k]), log_g);
      for (std::size_t i = 0; i < 4 && 4 * k + i < n; ++i) p.h[4 * k + i] = h[static_cast<int>(i)];
    });
    if (grad_h) {
      const double s = adke_.exponent(), attraction = eos_.attraction();
      for_each_item(n, LoopCost::few_operations, [&](std::size_t a) {
        h_dot_[a] = s * p.h[a] * (relative_pilot_rate_[a] - mean_rate);
        if (range_work)
          cohesive_work_weight_[a] =
              CohesiveRangeWork<D>::weight(attraction, range_H.c, p.m[a], h_dot_[a]);
      });
    }
    lane_arrays_.set_smoothing_lengths(p.h);
    if (!list.still_valid(p.x, &p.h)) this->rebuild_neighbor_list(p);
  }

  template <bool kSensitivity>
  void density_pass(Particles<D>& p, const std::vector<Vec>& v, const std::vector<double>* U) {
    const CohesiveRange range_H = this->params_.cohesive_range();
    const auto& m = p.m;
    const auto& h = p.h;
    const double attraction = eos_.attraction();
    const SummationDensity<D> density{m.data()};
    const CohesiveDensity<D> cohesive_density{m.data()};
    const CohesiveForce<D> cohesion{attraction, v.data()};
    const PairGeometry<D> geometry{p.x, h, this->params_.h0, range_H, m, &lane_arrays_};
    auto finish_densities = [&](std::size_t a, const auto& s) {
      p.rho[a] = density.total(a, Kernel::value(0.0, h[a]), s);
      p.rho_bar[a] = cohesive_density.total(a, Kernel::value(0.0, range_H.of_particle(h[a])), s);
      const Rates<D>& r = s;
      p.dUdt[a] = r.dUdt;
      for (int d = 0; d < D; ++d) p.acc[a][d] = r.acc[d];
      if (U) update_thermo(p, a, *U);
    };
    PassCounts counts;
    if constexpr (kSensitivity) {
      const std::size_t n = p.size();
      omega_.resize(n);
      const CohesiveRangeSensitivity<D> sensitivity;
      const CohesiveRangeWork<D> range_work{cohesive_work_weight_.data()};
      const double c = range_H.c;
      // 6 doubles (2-D) or 7 (3-D) padded to 8 on a 64-byte grid for the scalar pass: with 7
      // (56 bytes) most out[b] straddled two cache lines (grad_h ran 4 % faster padded)
      using Out = PaddedPassOutputs<SmoothedDensitySum, CohesiveDensitySum, Rates<D>,
                                    CohesiveRangeSensitivitySum>;
      counts = short_pair_recording_pass<Out>(
          geometry, true,
          [&](std::size_t a, const auto& s) {  // Out, or Out without its padding
            finish_densities(a, s);
            // self term: d/dt of m_a W(0, c h_a) and its dH
            const double dW0 = m[a] * Kernel::h_derivative(0.0, c * h[a]);
            const CohesiveRangeSensitivitySum& sens = s;
            omega_[a] = c * m[a] * (sens.dW + dW0);
            // cohesive work -a d rho_bar_a/dt, its dh_a/dt part (CohesiveRangeWork)
            p.dUdt[a] -= attraction * 0.5 * c * h_dot_[a] * (sens.dW + 2.0 * dW0);
          },
          cohesive_density, cohesion, density, sensitivity, range_work);
    } else {
      using Out = PassOutputs<SmoothedDensitySum, CohesiveDensitySum, Rates<D>>;
      const bool grad_h = grad_h_active();  // with a fixed H: dW/dh for the pressure only
      if (grad_h) omega_.assign(p.size(), 0.0);
      counts = short_pair_recording_pass<Out>(geometry, grad_h, finish_densities,
                                              cohesive_density, cohesion, density);
    }
    this->pairs_h_ = counts.pairs_recorded;
    this->pairs_H_ = counts.pairs_in_range;
  }

  /// T and p of particle a from its U, and P = p/rho^2 where the pressure terms need it (one_pass
  /// and grad_h); the arrays are sized by densities and thermo.
  void update_thermo(Particles<D>& p, std::size_t a, const std::vector<double>& U) {
    p.T[a] = eos_.temperature(U[a], p.rho_bar[a]);
    this->bad_density_[a] = !(p.rho[a] < density_limit_);
    p.p[a] = eos_.repulsive_pressure(p.rho[a], p.T[a]);
    if (keeps_P()) P_[a] = p.p[a] / (p.rho[a] * p.rho[a]);
  }

  /// The closing kick (if any) of particle a, whose rates are final.
  void close(Particles<D>& p, std::size_t a) {
    if (!kick_) return;
    const double half = kick_->half_dt;
    p.v[a] += half * p.acc[a];
    p.U[a] += half * p.dUdt[a];
    update_thermo(p, a, p.U);
  }

  void size_thermo_outputs(std::size_t n) {
    this->bad_density_.resize(n);
    if (keeps_P()) P_.resize(n);
  }

  template <bool kGradH>
  void gradients(Particles<D>& p, const std::vector<Vec>& v) {
    const PhysicsParams& params = this->params_;
    const VelocityGradient<D> velocity_gradient{v.data()};
    const TemperatureGradient<D> temperature_gradient{p.T.data()};
    auto finish_gradients = [&](std::size_t a, const auto& s) {
      const double inv_rho = 1.0 / p.rho[a];
      const VelocityGradientSum<D>& gv = s;
      const TemperatureGradientSum<D>& gt = s;
      Mat G;
      Vec gT;
      for (int i = 0; i < D; ++i) {
        for (int j = 0; j < D; ++j) G(i, j) = gv.G[i * D + j] * inv_rho;
        gT[i] = gt.grad_T[i] * inv_rho;
      }
      p.grad_v[a] = G;
      const Mat S = newtonian_stress<D>(G, p.p[a], params.shear_viscosity, params.bulk_viscosity);
      p.stress_over_rho2[a] = S * (inv_rho * inv_rho);
      p.heat_over_rho2[a] = fourier_heat_flux<D>(gT, params.conductivity) * (inv_rho * inv_rho);
    };
    if constexpr (kGradH) {
      const std::size_t n = p.size();
      lambda_h_.resize(n);
      const bool symmetric = params.energy_form == EnergyForm::Symmetric;
      const PressureSensitivity<D> sensitivity{P_.data(), h_dot_.data(), symmetric};
      const double attraction = eos_.attraction();
      using Out =
          PassOutputs<VelocityGradientSum<D>, TemperatureGradientSum<D>, PressureSensitivitySum>;
      short_pair_pass<Out>(
          this->pairs_, p, true,
          [&](std::size_t a, const Out& s) {
            finish_gradients(a, s);
            const PressureSensitivitySum& ps = s;
            const double m = p.m[a], h = p.h[a];
            const double dW0 = m * Kernel::h_derivative(0.0, h);  // self term
            const double Pi = m * (ps.pi + P_[a] * dW0);
            p.dUdt[a] += ps.work + P_[a] * dW0 * h_dot_[a];  // P_a d rho_a/dt, its dh/dt part
            lambda_h_[a] = (Pi - attraction * omega_[a]) * h;
          },
          velocity_gradient, temperature_gradient, sensitivity);
    } else {
      using Out = PassOutputs<VelocityGradientSum<D>, TemperatureGradientSum<D>>;
      short_pair_pass<Out>(this->pairs_, p, false, finish_gradients, velocity_gradient,
                           temperature_gradient);
    }
  }

  /// The stress and heat-flux rates; with kGradHForce, in the same parallel region, the dh/dx
  /// force over the pilot pairs (grad_h_force's pass: both need only the gradients pass).
  template <bool kGradHForce>
  void rates(Particles<D>& p, const std::vector<Vec>& v) {
    const bool symmetric = this->params_.energy_form == EnergyForm::Symmetric;
    const StressMomentumFlux<D> stress{v.data(), p.stress_over_rho2.data(), symmetric};
    const HeatFlux<D> heat{p.heat_over_rho2.data()};
    using Out = PassOutputs<Rates<D>>;
    auto finish = [&](std::size_t a, const Out& s) {
      const Rates<D>& r = s;
      for (int d = 0; d < D; ++d) p.acc[a][d] += r.acc[d];
      p.dUdt[a] += r.dUdt;
      if (!symmetric)
        p.dUdt[a] += StressMomentumFlux<D>::asymmetric_work(p.rho[a], p.stress_over_rho2[a],
                                                            p.grad_v[a]);
      if constexpr (!kGradHForce) close(p, a);  // else after the force's finish
    };
    if constexpr (kGradHForce) {
      const GradHForce<D> force = grad_h_force_term(p);
      auto force_body =
          detail::listed_chunk_body<GradHForceOut, D>(pilot_chunks_, lane_arrays_, force);
      auto force_finish = grad_h_force_finish(p);
      WithFieldPass<GradHForceOut, decltype(force_body), decltype(force_finish)> with_force{
          this->pairs_, force_body, force_finish};
      short_pair_pass<Out>(with_force, p, false, finish, stress, heat);
    } else {
      short_pair_pass<Out>(this->pairs_, p, false, finish, stress, heat);
    }
  }

  /// Pressure, viscosity and conduction in one pass over the short pairs (one_pass).
  template <bool kGradH>
  void one_pass(Particles<D>& p, const std::vector<Vec>& v) {
    const PhysicsParams& params = this->params_;
    const std::size_t n = p.size();
    const bool symmetric = params.energy_form == EnergyForm::Symmetric;
    const PressureForce<D> pressure{v.data(), P_.data(), symmetric};
    const PairViscosity<D> viscosity{
        v.data(), p.rho.data(),
        PairViscosityCoefficients::of(D, params.shear_viscosity, params.bulk_viscosity)};
    const ClearyMonaghanConduction<D> conduction{p.T.data(), p.rho.data(),
                                                 params.conductivity};
    // no per-particle gradients: the stress is the pressure's (for pair_virial and outputs)
    for_each_item(n, LoopCost::few_operations, [&](std::size_t a) {
      p.grad_v[a].setZero();
      p.stress_over_rho2[a] = -P_[a] * Mat::Identity();
      p.heat_over_rho2[a].setZero();
    });
    auto add_rates = [&](std::size_t a, const Rates<D>& r) {
      for (int d = 0; d < D; ++d) p.acc[a][d] += r.acc[d];
      p.dUdt[a] += r.dUdt;
    };
    if constexpr (kGradH) {
      lambda_h_.resize(n);
      const PressureSensitivity<D> sensitivity{P_.data(), h_dot_.data(), symmetric};
      const double attraction = eos_.attraction();
      using Out = PassOutputs<Rates<D>, PressureSensitivitySum>;
      short_pair_pass<Out>(
          this->pairs_, p, true,
          [&](std::size_t a, const Out& s) {
            add_rates(a, s);
            const PressureSensitivitySum& ps = s;
            const double m = p.m[a], h = p.h[a];
            const double dW0 = m * Kernel::h_derivative(0.0, h);
            p.dUdt[a] += ps.work + P_[a] * dW0 * h_dot_[a];
            lambda_h_[a] = (m * (ps.pi + P_[a] * dW0) - attraction * omega_[a]) * h;
          },
          pressure, viscosity, conduction, sensitivity);
    } else {
      using Out = PassOutputs<Rates<D>>;
      short_pair_pass<Out>(
          this->pairs_, p, false,
          [&](std::size_t a, const Out& s) {
            add_rates(a, s);
            close(p, a);
          },
          pressure,
          viscosity, conduction);
    }
  }

  /// The density pass's neighbour pass, leaving its pairs within h_ab for the passes after it:
  /// stored (with dW/dh when h_derivatives) or marked (`kernel.pair_records`).
  template <class Out, class Finish, class... Terms>
  PassCounts short_pair_recording_pass(const PairGeometry<D>& geometry, bool h_derivatives,
                                       Finish&& finish, const Terms&... terms) {
    auto recording = [&](auto&& pass) {
      if (this->params_.marked_pair_records) return pass(PairMarkRecord{&short_marks_});
      return pass(PairRecord{&this->short_pairs_, h_derivatives ? &short_dwdh_ : nullptr});
    };
    // four pairs at a time where every term has a lane form (core/lane_pair_pass.h)
    if constexpr (lane_pass_available<Out, Terms...>) {
      if (!geometry.cohesive.fixed())
        return recording([&](auto record) {
          return lane_neighbor_pass<Kernel, Out>(this->pairs_, this->list_, geometry, record,
                                                 finish, terms...);
        });
    }
    return recording([&](auto record) {
      return neighbor_pass<Kernel, Out>(this->pairs_, this->list_, geometry, record, finish,
                                        terms...);
    });
  }

  /// A pass of Smoothing terms over the pairs the density pass left, stored or marked, with
  /// dW/dh when h_derivatives (then the density pass recorded them with h_derivatives); acc is
  /// the PairAccumulator, or a WithFieldPass to run another pass in the same region.
  template <class Out, class Acc, class Finish, class... Terms>
  void short_pair_pass(Acc& acc, const Particles<D>& p, bool h_derivatives, Finish&& finish,
                       const Terms&... terms) {
    if (this->params_.marked_pair_records) {
      const PairGeometry<D> geometry{p.x, p.h, this->params_.h0, this->params_.cohesive_range(),
                                     p.m};
      marked_pair_pass<Kernel, Out>(acc, this->list_, geometry, short_marks_, h_derivatives,
                                    std::forward<Finish>(finish), terms...);
    } else {
      listed_pair_pass<PairRange::Smoothing, Out>(
          acc,
          ListedPairs{this->short_pairs_, h_derivatives ? &short_dwdh_ : nullptr,
                      this->list_.write_windows()},
          p.x, p.m, std::forward<Finish>(finish), terms...);
    }
  }

  using GradHForceOut = PassOutputs<GradHForceSum<D>>;

  /// The dh/dx force's term, with psi_a = s (Lambda_a h_a - <Lambda h>) / rho_hat_a (grad_h.h).
  GradHForce<D> grad_h_force_term(const Particles<D>& p) {
    const std::size_t n = p.size();
    double mean = 0.0;  // serial: the same for every thread count
    for (std::size_t a = 0; a < n; ++a) mean += lambda_h_[a];
    mean /= static_cast<double>(n);
    psi_.resize(n);
    const double s = adke_.exponent();
    for (std::size_t a = 0; a < n; ++a) psi_[a] = s * (lambda_h_[a] - mean) / p.rho_pilot[a];
    return GradHForce<D>{psi_.data()};
  }
  /// The dh/dx force's finish, the last of an evaluation: it closes the particle.
  auto grad_h_force_finish(Particles<D>& p) {
    return [this, &p](std::size_t a, const GradHForceSum<D>& sum) {
      const double inv_m = 1.0 / p.m[a];
      for (int d = 0; d < D; ++d) p.acc[a][d] += sum.force[d] * inv_m;
      close(p, a);
    };
  }

  /// The dh/dx force over the pilot pairs, a pass of its own (after one_pass).
  void grad_h_force(Particles<D>& p) {
    const GradHForce<D> force = grad_h_force_term(p);
    lane_listed_chunk_pass<GradHForceOut>(this->pairs_, pilot_chunks_, lane_arrays_,
                                          grad_h_force_finish(p), force);
  }

  Eos eos_;
  double density_limit_;  // the EOS's, once (van der Waals: 1/b, a division each particle)
  AdaptiveKernel adke_;
  // grad-h state of the current evaluation
  LaneArrays<D> lane_arrays_;  // x, h and m for the lane passes (and x, m for grad_h's force)
  const ClosingKick* kick_ = nullptr;  // of the current stress_and_heat
  ChunkLists pilot_chunks_;  // the pilot pass's chunks of pairs within h0 with F(r, h0)
  ScalarLists short_dwdh_;  // dW/dh of the short pairs
  PairMarks short_marks_;   // or only marks for them (kernel.pair_records: marked)
  std::vector<double> log_rho_pilot_;        // log rho_hat_a
  std::vector<double> relative_pilot_rate_;  // (d rho_hat_a/dt) / rho_hat_a
  std::vector<double> h_dot_, cohesive_work_weight_, omega_, P_, lambda_h_, psi_;
};

}  // namespace

template <int D>
void RightHandSide<D>::rebuild_neighbor_list(const Particles<D>& p) {
  const double h0 = params_.h0;
  const CohesiveRange range_H = params_.cohesive_range();
  // the list covers max(h0, H_ab, h_ab): with a fixed H, the longest of h0 and H, and h_ab
  const double min_reach = range_H.fixed() ? std::max(h0, range_H.length) : h0;
  const double c = range_H.fixed() ? 1.0 : range_H.c;
  list_.set_storage(params_.coded_neighbor_list ? NeighborList<D>::Storage::Coded
                                                 : NeighborList<D>::Storage::Indices);
  list_.build(p.x, p.h, min_reach, c, params_.neighbor_skin, h0);
}

template <int D>
std::unique_ptr<RightHandSide<D>> make_right_hand_side(const PhysicsParams& params) {
  return with_kernel<D>(params.kernel, [&](auto kernel) {
    using Kernel = decltype(kernel);
    return std::visit(
        [&](const auto& eos) -> std::unique_ptr<RightHandSide<D>> {
          using Eos = std::decay_t<decltype(eos)>;
          return std::make_unique<PairPhysics<D, Kernel, Eos>>(params, eos);
        },
        params.eos);
  });
}

template class RightHandSide<2>;
template class RightHandSide<3>;
template std::unique_ptr<RightHandSide<2>> make_right_hand_side<2>(const PhysicsParams&);
template std::unique_ptr<RightHandSide<3>> make_right_hand_side<3>(const PhysicsParams&);

}  // namespace sphdrop
