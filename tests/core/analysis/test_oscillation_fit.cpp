// Damped-cosine fits of D(t): exact recovery, honest error bars under correlated noise, and
// the choice between an exponential and a linear (friction-like) envelope.
#include "core/analysis/oscillation_fit.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace sphdrop::analysis;

namespace {
constexpr double pi = 3.14159265358979323846;

struct Series {
  std::vector<double> t, D;
};

Series damped(double period, double gamma, double A, double phase, double offset, double t_end,
              double dt, bool linear_envelope = false) {
  Series s;
  const double w = 2 * pi / period;
  for (double t = 0; t <= t_end + 1e-9; t += dt) {
    const double env = linear_envelope ? 1 - gamma * t : std::exp(-gamma * t);
    s.t.push_back(t);
    s.D.push_back(offset + A * env * std::cos(w * t + phase));
  }
  return s;
}

// adds AR(1) noise of standard deviation sd and correlation phi between samples
void add_noise(Series& s, double sd, double phi, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  double v = sd * n01(rng);
  const double kick = sd * std::sqrt(1 - phi * phi);
  for (double& d : s.D) {
    d += v;
    v = phi * v + kick * n01(rng);
  }
}
}  // namespace

TEST_CASE("an exact damped cosine is recovered", "[analysis][fit]") {
  const Series s = damped(56.0, 0.012, 0.18, 0.3, -0.004, 250, 0.1);
  const OscillationFit f = fit_oscillation(s.t, s.D, Envelope::Exponential);
  REQUIRE(f.ok);
  CHECK(f.period == Approx(56.0).epsilon(1e-8));
  CHECK(f.damping == Approx(0.012).epsilon(1e-7));
  CHECK(f.amplitude == Approx(0.18).epsilon(1e-7));
  CHECK(f.phase == Approx(0.3).epsilon(1e-6));
  CHECK(f.offset == Approx(-0.004).epsilon(1e-6));
  CHECK(f.rms_residual < 1e-10);
}

TEST_CASE("the fit window: only [from, to] is used", "[analysis][fit]") {
  Series s = damped(40.0, 0.02, 0.1, 0.0, 0.0, 300, 0.2);
  for (std::size_t i = 0; i < s.t.size(); ++i)
    if (s.t[i] < 50) s.D[i] += 0.05 * std::sin(s.t[i]);  // a transient before t = 50
  const OscillationFit f = fit_oscillation(s.t, s.D, Envelope::Exponential, 50, 250);
  REQUIRE(f.ok);
  CHECK(f.t_start == Approx(50.0));
  CHECK(f.t_end == Approx(250.0));
  CHECK(f.period == Approx(40.0).epsilon(1e-8));
  // amplitude at the start of the window
  CHECK(f.amplitude == Approx(0.1 * std::exp(-0.02 * 50)).epsilon(1e-6));
}

TEST_CASE("fit errors under correlated noise match the scatter over realisations",
          "[analysis][fit]") {
  const int trials = 40;
  double p1 = 0, p2 = 0, g1 = 0, g2 = 0, perr = 0, gerr = 0;
  for (int k = 0; k < trials; ++k) {
    Series s = damped(56.0, 0.01, 0.15, 0.0, 0.0, 200, 0.25);
    add_noise(s, 0.01, 0.95, 40 + k);  // correlation time ~ 20 samples, 5 time units
    const OscillationFit f = fit_oscillation(s.t, s.D, Envelope::Exponential);
    REQUIRE(f.ok);
    p1 += f.period, p2 += f.period * f.period, perr += f.period_error;
    g1 += f.damping, g2 += f.damping * f.damping, gerr += f.damping_error;
  }
  const double p_scatter = std::sqrt(p2 / trials - (p1 / trials) * (p1 / trials));
  const double g_scatter = std::sqrt(g2 / trials - (g1 / trials) * (g1 / trials));
  CHECK(p1 / trials == Approx(56.0).margin(3 * p_scatter / std::sqrt(trials) + 1e-3));
  // within a factor 1.5 either way (40 realisations give the scatter to about 11 %)
  CHECK(perr / trials > p_scatter / 1.5);
  CHECK(perr / trials < p_scatter * 1.5);
  CHECK(gerr / trials > g_scatter / 1.5);
  CHECK(gerr / trials < g_scatter * 1.5);
}

TEST_CASE("friction-like decay: the linear envelope fits better and gives the decrement",
          "[analysis][fit]") {
  // amplitude 0.17 falling by 0.02 every half-period (28): beta = 0.02 / (0.17 * 28)
  const double beta = 0.02 / (0.17 * 28.0);
  const Series lin = damped(56.0, beta, 0.17, 0.0, 0.0, 200, 0.1, true);
  const OscillationFit fl = fit_oscillation(lin.t, lin.D, Envelope::Linear);
  const OscillationFit fe = fit_oscillation(lin.t, lin.D, Envelope::Exponential);
  REQUIRE(fl.ok);
  CHECK(fl.damping == Approx(beta).epsilon(1e-6));
  CHECK(fl.amplitude * fl.damping * 0.5 * fl.period == Approx(0.02).epsilon(1e-6));
  CHECK(fl.rms_residual < 0.1 * fe.rms_residual);
  // and the other way round for an exponential decay
  const Series ex = damped(56.0, 0.01, 0.17, 0.0, 0.0, 200, 0.1);
  CHECK(fit_oscillation(ex.t, ex.D, Envelope::Exponential).rms_residual <
        0.1 * fit_oscillation(ex.t, ex.D, Envelope::Linear).rms_residual);
}

TEST_CASE("no oscillation, no fit", "[analysis][fit]") {
  Series s;
  for (double t = 0; t < 100; t += 0.5) s.t.push_back(t), s.D.push_back(0.1 * std::exp(-t / 20));
  CHECK_FALSE(fit_oscillation(s.t, s.D, Envelope::Exponential).ok);
  CHECK_FALSE(fit_oscillation({0, 1, 2}, {0, 1, 0}, Envelope::Exponential).ok);
}
