// Least-squares fits of a deformation history D(t) (docs/theory.md, "Fits"):
//   exponential damping    D(t) = c + e^{-gamma s} (a1 cos(omega s) + a2 sin(omega s)),
//   linear (friction-like)  D(t) = c + (1 - beta s) (a1 cos(omega s) + a2 sin(omega s)),
// with s = t - t_start. The exponential envelope is that of a linear damped oscillator
// (viscous damping); the linear envelope, amplitude falling by the same amount every
// half-period, is that of Coulomb (dry) friction. Whichever has the smaller residual describes
// the run better.
//
// Levenberg-Marquardt (Eigen's unsupported LevenbergMarquardt module, MINPACK's lmder), started
// from the best point of a grid over (omega, gamma) on which the model is linear in (c, a1, a2).
// Parameter errors: the covariance s^2 (J^T J)^-1 of the fit, s^2 the residual variance,
// multiplied by 2 tau with tau the integrated autocorrelation time of the residuals in
// samples (statistics.h), because neighbouring samples of D(t) are not independent.
#pragma once

#include <cstddef>
#include <vector>

namespace sphdrop::analysis {

enum class Envelope { Exponential, Linear };

struct OscillationFit {
  Envelope envelope = Envelope::Exponential;
  bool ok = false;          // converged with at least 8 samples per period and a full period
  double t_start = 0, t_end = 0;
  double offset = 0, amplitude = 0, phase = 0;  // D = offset + A env(s) cos(omega s + phase)
  double omega = 0, omega_error = 0;
  double period = 0, period_error = 0;
  /// Exponential: gamma (1/time). Linear: beta, the relative amplitude loss per unit time, so
  /// that the amplitude falls by amplitude * beta * period / 2 every half-period.
  double damping = 0, damping_error = 0;
  double offset_error = 0, amplitude_error = 0;
  double rms_residual = 0;          // of D
  double residual_tau = 0.5;        // autocorrelation time of the residuals, in samples
  std::size_t samples = 0;
};

/// Fits D(t) on t_start <= t <= t_end (t_end <= t_start: to the end of the series).
OscillationFit fit_oscillation(const std::vector<double>& t, const std::vector<double>& D,
                               Envelope envelope, double t_start = 0, double t_end = 0);

}  // namespace sphdrop::analysis
