// Error bars for time series and fits of run histories (docs/theory.md, "Error bars").
//
// Successive samples of a run (rows of energy.csv, snapshots) are correlated, so the naive
// standard error sqrt(var/n) of their mean is too small by sqrt(2 tau), tau the integrated
// autocorrelation time in samples. Two estimates of the honest error:
//   - blocking (Flyvbjerg & Petersen, J. Chem. Phys. 91 (1989) 461): average neighbouring
//     pairs of samples repeatedly; the naive error of the block means grows with the block size
//     until the blocks are uncorrelated, then stays on a plateau, which is the standard error.
//     The level is chosen by the criterion of Lee et al., Phys. Rev. E 83 (2011) 066706;
//   - the integrated autocorrelation time with Sokal's automatic window (Sokal, "Monte Carlo
//     methods in statistical mechanics", Cargese lectures 1996, sec. 3): tau = 1/2 +
//     sum_{t=1}^{M} rho(t), M the smallest lag with M >= 5 tau(M); error sqrt(2 tau var / n).
#pragma once

#include <cstddef>
#include <vector>

namespace sphdrop::analysis {

/// Mean of a correlated series with its blocking standard error.
struct BlockAverage {
  double mean = 0;
  double std_error = 0;        // at the plateau (or the largest level tried, see converged)
  double naive_error = 0;      // sqrt(var / n), as if the samples were independent
  double std_dev = 0;          // of the samples
  std::size_t samples = 0;
  std::size_t block_size = 1;  // samples per block at the chosen level
  bool converged = false;      // the chosen level has at least 8 blocks
  std::vector<double> level_errors;  // naive error of the block means at block size 2^k
};
/// Needs at least 2 samples (else mean only, errors 0).
BlockAverage block_average(const std::vector<double>& series);

/// Integrated autocorrelation time in samples (1/2 for uncorrelated samples), Sokal's window.
double autocorrelation_time(const std::vector<double>& series);

/// Straight line y = intercept + slope x by least squares. With per-point errors sigma_y the
/// fit is weighted and the parameter errors come from them (chi2 reported); without, the
/// errors are scaled by the scatter about the line (needs at least 3 points).
struct LinearFit {
  double intercept = 0, slope = 0;
  double intercept_error = 0, slope_error = 0, covariance = 0;
  double chi2_per_dof = 0;  // weighted fits; the residual variance otherwise
  std::size_t points = 0;
  double at(double x) const { return intercept + slope * x; }
};
LinearFit linear_fit(const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& sigma_y = {});

}  // namespace sphdrop::analysis
