#include "core/analysis/statistics.h"

#include <algorithm>
#include <cmath>

namespace sphdrop::analysis {

namespace {

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

// sum of squared deviations / n
double variance_of(const std::vector<double>& v, double mean) {
  double s = 0;
  for (double x : v) s += (x - mean) * (x - mean);
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

constexpr std::size_t kMinBlocks = 8;

}  // namespace

BlockAverage block_average(const std::vector<double>& series) {
  BlockAverage out;
  out.samples = series.size();
  out.mean = mean_of(series);
  if (series.size() < 2) return out;
  const double var = variance_of(series, out.mean);
  const double n = static_cast<double>(series.size());
  out.std_dev = std::sqrt(var * n / (n - 1));
  out.naive_error = std::sqrt(var / (n - 1));
  std::vector<double> blocks = series;
  std::vector<std::size_t> sizes;
  for (std::size_t size = 1; blocks.size() >= 2; size *= 2) {
    const double nb = static_cast<double>(blocks.size());
    out.level_errors.push_back(std::sqrt(variance_of(blocks, mean_of(blocks)) / (nb - 1)));
    sizes.push_back(size);
    std::vector<double> next(blocks.size() / 2);
    for (std::size_t i = 0; i < next.size(); ++i) next[i] = 0.5 * (blocks[2 * i] + blocks[2 * i + 1]);
    blocks.swap(next);
  }
  // the optimal level (Lee et al., Phys. Rev. E 83 (2011) 066706, eq. 14, as in pyblock): the
  // smallest block size B with B^3 > 2 n (err_B / err_1)^4; usable with >= kMinBlocks blocks
  const double e0 = out.level_errors.front();
  for (std::size_t k = 0; k < out.level_errors.size(); ++k) {
    const double B = static_cast<double>(sizes[k]);
    const double ratio = e0 > 0 ? out.level_errors[k] / e0 : 1.0;
    if (B * B * B > 2.0 * n * ratio * ratio * ratio * ratio) {
      out.std_error = out.level_errors[k];
      out.block_size = sizes[k];
      out.converged = (series.size() >> k) >= kMinBlocks;
      return out;
    }
  }
  // never reached: the series is too short for its correlation; the largest error, a bound
  for (double e : out.level_errors) out.std_error = std::max(out.std_error, e);
  out.block_size = sizes.back();
  return out;
}

double autocorrelation_time(const std::vector<double>& series) {
  const std::size_t n = series.size();
  if (n < 3) return 0.5;
  const double m = mean_of(series);
  const double c0 = variance_of(series, m);
  if (!(c0 > 0)) return 0.5;
  double tau = 0.5;
  for (std::size_t t = 1; t < n; ++t) {
    double c = 0;
    for (std::size_t i = 0; i + t < n; ++i) c += (series[i] - m) * (series[i + t] - m);
    tau += c / (static_cast<double>(n) * c0);
    if (static_cast<double>(t) >= 5.0 * tau) break;
  }
  return std::max(tau, 0.5);
}

LinearFit linear_fit(const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& sigma_y) {
  LinearFit f;
  const std::size_t n = std::min(x.size(), y.size());
  f.points = n;
  if (n < 2) return f;
  const bool weighted = sigma_y.size() >= n;
  double S = 0, Sx = 0, Sy = 0, Sxx = 0, Sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double w = weighted ? 1.0 / (sigma_y[i] * sigma_y[i]) : 1.0;
    S += w, Sx += w * x[i], Sy += w * y[i], Sxx += w * x[i] * x[i], Sxy += w * x[i] * y[i];
  }
  const double det = S * Sxx - Sx * Sx;
  if (!(det > 0)) return f;
  f.slope = (S * Sxy - Sx * Sy) / det;
  f.intercept = (Sxx * Sy - Sx * Sxy) / det;
  double chi2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = y[i] - f.at(x[i]);
    chi2 += weighted ? r * r / (sigma_y[i] * sigma_y[i]) : r * r;
  }
  const double dof = static_cast<double>(n) - 2.0;
  f.chi2_per_dof = dof > 0 ? chi2 / dof : 0.0;
  // weighted: errors from sigma_y; unweighted: from the residual variance (needs dof > 0)
  const double scale = weighted ? 1.0 : f.chi2_per_dof;
  f.slope_error = std::sqrt(scale * S / det);
  f.intercept_error = std::sqrt(scale * Sxx / det);
  f.covariance = -scale * Sx / det;
  return f;
}

}  // namespace sphdrop::analysis
