// Wendland's C2 kernel with support radius h (H. Wendland, Adv. Comput. Math. 4 (1995) 389;
// as an SPH kernel: W. Dehnen & H. Aly, MNRAS 425 (2012) 1068, table 1):
//   W(r, h) = C_d / h^d * (1 - q)^4 (1 + 4q),  q = r/h < 1, else 0,
//   C_2 = 7/pi, C_3 = 21/(2 pi),
//   dW/dr = -20 C_d / h^(d+1) * q (1 - q)^3,
//   F = (1/r) dW/dr = -20 C_d / h^(d+2) (1 - q)^3,
//   dW/dh = -C_d / h^(d+1) * (1 - q)^3 [d (1 - q)(1 + 4q) - 20 q^2]  (= -(d W + r dW/dr) / h).
// Its Fourier transform is positive, so it does not pair particles (no pairing instability,
// Dehnen & Aly 2012, sec. 3).
#pragma once

#include <cmath>

namespace sphdrop {

template <int D>
struct WendlandC2Kernel {
  static_assert(D == 2 || D == 3, "Wendland C2 kernel is provided for 2-D and 3-D");
  static constexpr const char* name = "wendland_c2";
  static constexpr int dimension = D;
  static constexpr double pi = 3.14159265358979323846;
  static constexpr double norm = D == 2 ? 7.0 / pi : 21.0 / (2.0 * pi);

  template <class R>
  static R inv_pow_d(R inv_h) { return D == 2 ? inv_h * inv_h : inv_h * inv_h * inv_h; }

  static double value(double r, double h) { return value_inv(r, 1.0 / h); }
  static double value_inv(double r, double inv_h) {
    const double q = r * inv_h;
    if (q >= 1.0) return 0.0;
    const double s = 1.0 - q, s2 = s * s;
    return norm * inv_pow_d(inv_h) * s2 * s2 * (1.0 + 4.0 * q);
  }

  static double radial_derivative(double r, double h) {
    const double inv_h = 1.0 / h, q = r * inv_h;
    if (q >= 1.0) return 0.0;
    const double s = 1.0 - q;
    return -20.0 * norm * inv_pow_d(inv_h) * inv_h * q * s * s * s;
  }

  static double gradient_factor(double r, double h) { return gradient_factor_inv(r, 1.0 / h); }
  static double gradient_factor_inv(double r, double inv_h) {
    const double q = r * inv_h;
    if (q >= 1.0) return 0.0;
    const double s = 1.0 - q;
    return -20.0 * norm * inv_pow_d(inv_h) * inv_h * inv_h * s * s * s;
  }

  static double h_derivative(double r, double h) { return h_derivative_inv(r, 1.0 / h); }
  static double h_derivative_inv(double r, double inv_h) {
    const double q = r * inv_h, s = 1.0 - q;
    if (q >= 1.0) return 0.0;
    return -norm * inv_pow_d(inv_h) * inv_h * s * s * s * (D * s * (1.0 + 4.0 * q) - 20.0 * q * q);
  }

  /// (R: double, or Lanes for four pairs at once; no range check: the caller masks q >= 1.)
  template <class R>
  struct ValueAndFactor {
    R value, factor;
  };
  template <class R>
  static ValueAndFactor<R> value_and_factor_inv(R r, R inv_h) {
    const R q = r * inv_h, s = 1.0 - q;
    const R c = norm * inv_pow_d(inv_h), s3 = s * s * s;
    return {c * s3 * s * (1.0 + 4.0 * q), -20.0 * c * inv_h * inv_h * s3};
  }
};

}  // namespace sphdrop
