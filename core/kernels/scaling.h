// dW/dh from W and F. Every kernel of KernelList has the form W(r, h) = h^-d f(r/h), so
// differentiating at fixed r gives
//   dW/dh = -(d W + r dW/dr) / h = -(d W + r^2 F) / h,   F = (1/r) dW/dr
// (Lucy's and Wendland's closed forms of dW/dh are this identity expanded). The pair loops have
// W, F and r^2 of every pair already, so dW/dh costs three operations instead of a polynomial;
// the kernel test suite checks the identity against each kernel's own h_derivative.
#pragma once

namespace sphdrop {

template <int D>
inline double h_derivative_from_scaling(double w, double F, double r2, double inv_h) {
  return -(D * w + r2 * F) * inv_h;
}

}  // namespace sphdrop
