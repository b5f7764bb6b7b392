// Error bars of correlated series and straight-line fits, against processes with known answers.
#include "core/analysis/statistics.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace sphdrop::analysis;

namespace {

// AR(1): x_{i+1} = phi x_i + noise. Integrated autocorrelation time (1 + phi) / (2 (1 - phi))
// samples; stationary variance s^2 / (1 - phi^2).
std::vector<double> ar1(double phi, std::size_t n, unsigned seed, double mean = 0.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(n);
  double v = noise(rng) / std::sqrt(1 - phi * phi);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = mean + v;
    v = phi * v + noise(rng);
  }
  return x;
}

}  // namespace

TEST_CASE("blocking error of a correlated series: the true error, not the naive one",
          "[analysis][statistics]") {
  const double phi = 0.9, tau = (1 + phi) / (2 * (1 - phi));  // 9.5 samples
  const std::size_t n = 1 << 16;
  const auto x = ar1(phi, n, 11, 3.0);
  const BlockAverage b = block_average(x);
  const double var = 1.0 / (1 - phi * phi);
  const double true_error = std::sqrt(2 * tau * var / n);
  CHECK(b.mean == Approx(3.0).margin(4 * true_error));
  CHECK(b.std_error == Approx(true_error).epsilon(0.15));
  CHECK(b.converged);
  // the naive error is too small by sqrt(2 tau) = 4.4
  CHECK(b.naive_error == Approx(true_error / std::sqrt(2 * tau)).epsilon(0.1));
  CHECK(autocorrelation_time(x) == Approx(tau).epsilon(0.15));
}

TEST_CASE("blocking error of independent samples is the naive error", "[analysis][statistics]") {
  const auto x = ar1(0.0, 1 << 14, 5);
  const BlockAverage b = block_average(x);
  CHECK(b.std_error == Approx(1.0 / std::sqrt(double(1 << 14))).epsilon(0.15));
  CHECK(b.std_error == Approx(b.naive_error).epsilon(0.2));
  CHECK(autocorrelation_time(x) == Approx(0.5).margin(0.1));
}

TEST_CASE("the reported blocking error is the scatter of the mean over realisations",
          "[analysis][statistics]") {
  // 200 independent series of 4096 samples each: the spread of their means against the error
  // each one reports for itself
  const double phi = 0.8;
  double sum = 0, sum2 = 0, reported = 0;
  const int trials = 200;
  for (int k = 0; k < trials; ++k) {
    const BlockAverage b = block_average(ar1(phi, 4096, 100 + k));
    sum += b.mean, sum2 += b.mean * b.mean, reported += b.std_error;
  }
  const double scatter = std::sqrt(sum2 / trials - (sum / trials) * (sum / trials));
  CHECK(reported / trials == Approx(scatter).epsilon(0.2));
}

TEST_CASE("a series too short for its correlation is flagged", "[analysis][statistics]") {
  const BlockAverage b = block_average(ar1(0.995, 64, 3));
  CHECK_FALSE(b.converged);
  CHECK(b.std_error >= b.naive_error);
  CHECK(block_average({1.0}).std_error == 0.0);
}

TEST_CASE("straight-line fits: exact data, and errors that match the scatter",
          "[analysis][statistics]") {
  const std::vector<double> x{0.25, 0.5, 1, 2, 4};
  std::vector<double> y;
  for (double v : x) y.push_back(0.003 + 0.0141 * v);
  const LinearFit exact = linear_fit(x, y);
  CHECK(exact.slope == Approx(0.0141).epsilon(1e-12));
  CHECK(exact.intercept == Approx(0.003).epsilon(1e-10));
  CHECK(exact.slope_error < 1e-12);
  // noisy points with known sigma: reported errors against the spread over realisations
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  const std::vector<double> sigma{0.001, 0.001, 0.002, 0.002, 0.004};
  double s1 = 0, s2 = 0, i1 = 0, i2 = 0;
  const int trials = 2000;
  LinearFit f;
  for (int k = 0; k < trials; ++k) {
    std::vector<double> yn(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) yn[i] = y[i] + sigma[i] * noise(rng);
    f = linear_fit(x, yn, sigma);
    s1 += f.slope, s2 += f.slope * f.slope, i1 += f.intercept, i2 += f.intercept * f.intercept;
  }
  CHECK(s1 / trials == Approx(0.0141).epsilon(0.02));
  CHECK(std::sqrt(s2 / trials - (s1 / trials) * (s1 / trials)) == Approx(f.slope_error).epsilon(0.05));
  CHECK(std::sqrt(i2 / trials - (i1 / trials) * (i1 / trials)) == Approx(f.intercept_error).epsilon(0.05));
}
