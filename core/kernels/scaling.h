// dW/dh from W and F. Every kernel of KernelList has the form W(r, h) = h^-d f(r/h), so
// differentiating at fixed r gives
//   dW/dh = -(d W + r dW/dr) / h = -(d W + r^2 F) / h,   F = (1/r) dW/dr
// (Lucy's and Wendland's closed forms of dW/dh are this identity expanded). The pair loops have
// W, F and r^2 of every pair already, so dW/dh costs three operations instead of a polynomial;
// the kernel test suite checks the identity against each kernel's own h_derivative.
#pragma once

#include <cmath>

namespace sphdrop {

/// With r^2 F fused explicitly, so that every pass (scalar or four pairs at once, whatever the
/// compiler contracts elsewhere) gets the same bits. R: double, or Lanes (core/lanes.h).
template <int D, class R>
inline R h_derivative_from_scaling(R w, R F, R r2, R inv_h) {
  using std::fma;
  return -fma(r2, F, D * w) * inv_h;
}

}  // namespace sphdrop
