#include "core/analysis/oscillation_fit.h"

#include "core/analysis/analysis.h"
#include "core/analysis/statistics.h"

#include <Eigen/Dense>
#include <unsupported/Eigen/LevenbergMarquardt>

#include <cmath>
#include <limits>

namespace sphdrop::analysis {

namespace {

constexpr double two_pi = 6.28318530717958647692;

// parameters p = (c, a1, a2, damping, omega)
struct DampedCosine : Eigen::DenseFunctor<double> {
  DampedCosine(const std::vector<double>& s_, const std::vector<double>& d_, Envelope e)
      : Eigen::DenseFunctor<double>(5, static_cast<int>(s_.size())), s(s_), d(d_), envelope(e) {}

  const std::vector<double>& s;
  const std::vector<double>& d;
  Envelope envelope;

  double env(double damping, double si) const {
    return envelope == Envelope::Exponential ? std::exp(-damping * si) : 1.0 - damping * si;
  }
  // d env / d damping
  double env_rate(double damping, double si) const {
    return envelope == Envelope::Exponential ? -si * std::exp(-damping * si) : -si;
  }
  double model(const InputType& p, double si) const {
    return p[0] + env(p[3], si) * (p[1] * std::cos(p[4] * si) + p[2] * std::sin(p[4] * si));
  }
  int operator()(const InputType& p, ValueType& r) const {
    for (std::size_t i = 0; i < s.size(); ++i) r[static_cast<Eigen::Index>(i)] = model(p, s[i]) - d[i];
    return 0;
  }
  int df(const InputType& p, JacobianType& J) const {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto row = static_cast<Eigen::Index>(i);
      const double c = std::cos(p[4] * s[i]), sn = std::sin(p[4] * s[i]);
      const double e = env(p[3], s[i]);
      J(row, 0) = 1.0;
      J(row, 1) = e * c;
      J(row, 2) = e * sn;
      J(row, 3) = env_rate(p[3], s[i]) * (p[1] * c + p[2] * sn);
      J(row, 4) = e * s[i] * (-p[1] * sn + p[2] * c);
    }
    return 0;
  }
  /// With damping and omega fixed the model is linear in (c, a1, a2): solve for them and
  /// return the sum of squared residuals.
  double linear_solve(Eigen::VectorXd& p) const {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double e = env(p[3], s[i]);
      const Eigen::Vector3d basis(1.0, e * std::cos(p[4] * s[i]), e * std::sin(p[4] * s[i]));
      A += basis * basis.transpose();
      b += basis * d[i];
    }
    const Eigen::Vector3d x = A.ldlt().solve(b);
    p[0] = x[0], p[1] = x[1], p[2] = x[2];
    double sse = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double r = model(p, s[i]) - d[i];
      sse += r * r;
    }
    return std::isfinite(sse) ? sse : std::numeric_limits<double>::infinity();
  }
};

}  // namespace

OscillationFit fit_oscillation(const std::vector<double>& t, const std::vector<double>& D,
                               Envelope envelope, double t_start, double t_end) {
  OscillationFit out;
  out.envelope = envelope;
  const std::size_t n_all = std::min(t.size(), D.size());
  if (n_all < 8) return out;
  if (t_end <= t_start) t_end = t[n_all - 1];
  std::vector<double> tw, s, d;
  for (std::size_t i = 0; i < n_all; ++i)
    if (t[i] >= t_start && t[i] <= t_end) {
      tw.push_back(t[i]);
      d.push_back(D[i]);
    }
  if (tw.size() < 8) return out;
  out.t_start = tw.front();
  out.t_end = tw.back();
  for (double ti : tw) s.push_back(ti - out.t_start);
  out.samples = s.size();
  const double span = s.back();

  // starting point: the period from zero crossings (or twice the spacing of extrema) and the
  // decay of the extrema, refined on a grid where the model is linear in (c, a1, a2)
  const Oscillation rough = oscillation(tw, d);
  double omega0 = 0;
  if (rough.period > 0)
    omega0 = two_pi / rough.period;
  else if (rough.zero_crossings.size() >= 2)
    omega0 = two_pi / (2.0 * (rough.zero_crossings.back() - rough.zero_crossings.front()) /
                       static_cast<double>(rough.zero_crossings.size() - 1));
  else if (rough.extrema.size() >= 2)
    omega0 = two_pi / (2.0 * (rough.extrema[1][0] - rough.extrema[0][0]));
  if (!(omega0 > 0)) return out;
  const DampedCosine f(s, d, envelope);
  const double damping_max =
      envelope == Envelope::Exponential ? std::max(3.0 * rough.decay_rate, 0.5 * omega0) : 1.0 / span;
  Eigen::VectorXd p(5), best(5);
  double best_sse = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 40; ++i)
    for (int j = 0; j <= 20; ++j) {
      p[4] = omega0 * (0.7 + 0.6 * i / 40.0);
      p[3] = damping_max * j / 20.0;
      const double sse = f.linear_solve(p);
      if (sse < best_sse) best_sse = sse, best = p;
    }
  p = best;
  DampedCosine functor(s, d, envelope);
  Eigen::LevenbergMarquardt<DampedCosine> lm(functor);
  lm.setMaxfev(2000);
  const auto status = lm.minimize(p);

  Eigen::VectorXd r(static_cast<Eigen::Index>(s.size()));
  functor(p, r);
  Eigen::MatrixXd J(static_cast<Eigen::Index>(s.size()), 5);
  functor.df(p, J);
  const double dof = static_cast<double>(s.size()) - 5.0;
  const double s2 = r.squaredNorm() / dof;
  std::vector<double> residuals(r.data(), r.data() + r.size());
  out.residual_tau = autocorrelation_time(residuals);
  const Eigen::MatrixXd cov = (J.transpose() * J).inverse() * s2 * (2.0 * out.residual_tau);

  out.offset = p[0];
  out.amplitude = std::hypot(p[1], p[2]);
  out.phase = std::atan2(-p[2], p[1]);
  out.damping = p[3];
  out.omega = std::fabs(p[4]);
  out.period = two_pi / out.omega;
  out.offset_error = std::sqrt(cov(0, 0));
  out.damping_error = std::sqrt(cov(3, 3));
  out.omega_error = std::sqrt(cov(4, 4));
  out.period_error = out.period * out.omega_error / out.omega;
  if (out.amplitude > 0) {
    const double g1 = p[1] / out.amplitude, g2 = p[2] / out.amplitude;
    out.amplitude_error =
        std::sqrt(g1 * g1 * cov(1, 1) + g2 * g2 * cov(2, 2) + 2 * g1 * g2 * cov(1, 2));
  }
  out.rms_residual = std::sqrt(r.squaredNorm() / static_cast<double>(s.size()));
  const bool converged = status != Eigen::LevenbergMarquardtSpace::ImproperInputParameters &&
                         status != Eigen::LevenbergMarquardtSpace::TooManyFunctionEvaluation;
  const double samples_per_period = out.period * static_cast<double>(s.size()) / std::max(span, 1e-300);
  out.ok = converged && std::isfinite(out.period_error) && samples_per_period >= 8 &&
           span >= out.period;
  return out;
}

}  // namespace sphdrop::analysis
