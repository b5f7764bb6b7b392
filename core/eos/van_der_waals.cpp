#include "core/eos/van_der_waals.h"

#include <stdexcept>

namespace sphdrop {

namespace {

template <class F>
double bisect(F f, double lo, double hi, int iterations = 200) {
  double flo = f(lo);
  for (int i = 0; i < iterations; ++i) {
    const double mid = 0.5 * (lo + hi);
    const double fm = f(mid);
    if ((fm > 0) == (flo > 0)) {
      lo = mid;
      flo = fm;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace

Spinodal spinodal(const VanDerWaals& eos, double T) {
  if (!(T < eos.critical_temperature()))
    throw std::domain_error("spinodal: T must be below the critical temperature");
  auto g = [&](double rho) { return eos.dp_drho(rho, T); };
  const double rc = eos.critical_density();
  return {bisect(g, 1e-300, rc), bisect(g, rc, 1.0 / eos.b)};
}

Coexistence coexistence(const VanDerWaals& eos, double T) {
  const Spinodal s = spinodal(eos, T);
  const double p_high = eos.pressure(s.rho_low, T);
  const double p_low = std::max(0.0, eos.pressure(s.rho_high, T));
  // vapour root in (0, rho_low) solved in log(rho) because it can be ~1e-8
  auto vapour = [&](double p) {
    const double lr = bisect([&](double x) { return eos.pressure(std::exp(x), T) - p; },
                             std::log(1e-300), std::log(s.rho_low));
    return std::exp(lr);
  };
  auto liquid = [&](double p) {
    return bisect([&](double r) { return eos.pressure(r, T) - p; }, s.rho_high,
                  (1.0 - 1e-15) / eos.b);
  };
  // bisect the saturation pressure in log space on the chemical-potential difference
  auto dmu = [&](double lp) {
    const double p = std::exp(lp);
    return eos.chemical_potential(liquid(p), T) - eos.chemical_potential(vapour(p), T);
  };
  const double lo = std::log(std::max(p_low, 1e-300)), hi = std::log(p_high);
  const double p = std::exp(bisect(dmu, lo, hi));
  return {liquid(p), vapour(p), p};
}

}  // namespace sphdrop
