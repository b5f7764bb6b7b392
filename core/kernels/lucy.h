// Lucy's quartic kernel with support radius h (L. B. Lucy, AJ 82 (1977) 1013), the paper's:
//   W(r, h) = C_d / h^d * (1 + 3q)(1 - q)^3,  q = r/h < 1, else 0,
//   C_2 = 5/pi, C_3 = 105/(16 pi)  (so that the integral of W over space is 1).
//   dW/dr = -12 C_d / h^(d+1) * q (1 - q)^2,
//   grad_a W_ab = F(r) (x_a - x_b) with F = (1/r) dW/dr = -12 C_d / h^(d+2) (1 - q)^2,
//   dW/dh = -C_d / h^(d+1) * (1 - q)^2 [d (1 + 3q)(1 - q) - 12 q^2]  (= -(d W + r dW/dr) / h),
// which is finite at r = 0: no division by r anywhere. Lucy pairs particles under tension
// (the tensile instability; its Fourier transform changes sign, Dehnen & Aly 2012).
#pragma once

#include <cmath>

namespace sphdrop {

template <int D>
struct LucyKernel {
  static_assert(D == 2 || D == 3, "Lucy kernel is provided for 2-D and 3-D");
  static constexpr const char* name = "lucy";
  static constexpr int dimension = D;
  static constexpr double pi = 3.14159265358979323846;
  static constexpr double norm = D == 2 ? 5.0 / pi : 105.0 / (16.0 * pi);

  template <class R>
  static R inv_pow_d(R inv_h) { return D == 2 ? inv_h * inv_h : inv_h * inv_h * inv_h; }

  /// W(r, h).
  static double value(double r, double h) { return value_inv(r, 1.0 / h); }
  static double value_inv(double r, double inv_h) {
    const double q = r * inv_h;
    if (q >= 1.0) return 0.0;
    const double s = 1.0 - q;
    return norm * inv_pow_d(inv_h) * (1.0 + 3.0 * q) * s * s * s;
  }

  /// dW/dr.
  static double radial_derivative(double r, double h) {
    const double inv_h = 1.0 / h, q = r * inv_h;
    if (q >= 1.0) return 0.0;
    const double s = 1.0 - q;
    return -12.0 * norm * inv_pow_d(inv_h) * inv_h * q * s * s;
  }

  /// F(r) = (1/r) dW/dr, so that grad_a W_ab = F (x_a - x_b).
  static double gradient_factor(double r, double h) { return gradient_factor_inv(r, 1.0 / h); }
  static double gradient_factor_inv(double r, double inv_h) {
    const double q = r * inv_h;
    if (q >= 1.0) return 0.0;
    const double s = 1.0 - q;
    return -12.0 * norm * inv_pow_d(inv_h) * inv_h * inv_h * s * s;
  }

  /// dW/dh at fixed r.
  static double h_derivative(double r, double h) { return h_derivative_inv(r, 1.0 / h); }
  static double h_derivative_inv(double r, double inv_h) {
    const double q = r * inv_h, s = 1.0 - q;
    if (q >= 1.0) return 0.0;
    return -norm * inv_pow_d(inv_h) * inv_h * s * s * (D * (1.0 + 3.0 * q) * s - 12.0 * q * q);
  }

  /// W and F together for r inside the support (q < 1), sharing q, 1 - q and the normalisation.
  /// (R: double, or Lanes for four pairs at once; no range check: the caller masks q >= 1.)
  template <class R>
  struct ValueAndFactor {
    R value, factor;
  };
  template <class R>
  static ValueAndFactor<R> value_and_factor_inv(R r, R inv_h) {
    const R q = r * inv_h, s = 1.0 - q;
    const R c = norm * inv_pow_d(inv_h), s2 = s * s;
    return {c * (1.0 + 3.0 * q) * s2 * s, -12.0 * c * inv_h * inv_h * s2};
  }
};

}  // namespace sphdrop
