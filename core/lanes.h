// Four doubles in one SIMD register (AVX2's width), for pair terms evaluated on four pairs at
// once (core/lane_pair_pass.h). GCC and Clang vector extensions: +, -, *, / and comparisons
// map to single instructions; with a double on either side the double is broadcast. Without
// AVX the compiler splits each operation in two SSE2 halves; the results are the same.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace sphdrop {

struct Lanes {
  static constexpr int width = 4;
  using Reals = double __attribute__((vector_size(32)));
  Reals v;

  Lanes() = default;
  Lanes(double x) : v{x, x, x, x} {}  // NOLINT: a double broadcasts, as in a * lanes
  explicit Lanes(Reals r) : v(r) {}
  static Lanes of(double a, double b, double c, double d) { return Lanes(Reals{a, b, c, d}); }

  /// Four consecutive doubles from p (unaligned).
  static Lanes load(const double* p) {
    Lanes r;
    std::memcpy(&r.v, p, sizeof(r.v));
    return r;
  }
  void store(double* p) const { std::memcpy(p, &v, sizeof(v)); }
  double operator[](int i) const { return v[i]; }

  Lanes& operator+=(Lanes o) { v += o.v; return *this; }
  Lanes& operator-=(Lanes o) { v -= o.v; return *this; }
};

inline Lanes operator+(Lanes a, Lanes b) { return Lanes(a.v + b.v); }
inline Lanes operator-(Lanes a, Lanes b) { return Lanes(a.v - b.v); }
inline Lanes operator*(Lanes a, Lanes b) { return Lanes(a.v * b.v); }
inline Lanes operator/(Lanes a, Lanes b) { return Lanes(a.v / b.v); }
inline Lanes operator-(Lanes a) { return Lanes(-a.v); }

/// A lane-wise condition: all bits set where true.
struct LaneMask {
  using Bits = std::int64_t __attribute__((vector_size(32)));
  Bits bits;
  /// The first `count` lanes (0 to 4).
  static LaneMask first(int count) {
    const Bits index{0, 1, 2, 3};
    const std::int64_t c = count;
    return {reinterpret_cast<Bits>(index < Bits{c, c, c, c})};
  }
  /// Bit i set where lane i is true.
  unsigned to_bits() const {
#if defined(__AVX__)
    return static_cast<unsigned>(_mm256_movemask_pd(reinterpret_cast<__m256d>(bits)));
#else
    unsigned m = 0;
    for (int i = 0; i < Lanes::width; ++i) m |= static_cast<unsigned>(bits[i] != 0) << i;
    return m;
#endif
  }
};
inline LaneMask operator&(LaneMask a, LaneMask b) { return {a.bits & b.bits}; }
inline LaneMask operator<(Lanes a, Lanes b) {
  return {reinterpret_cast<LaneMask::Bits>(a.v < b.v)};
}

/// x where the mask is true, +0 elsewhere.
inline Lanes masked(Lanes x, LaneMask m) {
  return Lanes(reinterpret_cast<Lanes::Reals>(reinterpret_cast<LaneMask::Bits>(x.v) & m.bits));
}

inline Lanes sqrt(Lanes x) {
#if defined(__AVX__)
  return Lanes(reinterpret_cast<Lanes::Reals>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(x.v))));
#else
  return Lanes::of(std::sqrt(x[0]), std::sqrt(x[1]), std::sqrt(x[2]), std::sqrt(x[3]));
#endif
}

#if defined(__AVX2__) && defined(SPHDROP_LIBMVEC)
// glibc's libmvec, AVX2 variants (the x86_64 vector ABI names of exp and log, 4 lanes)
extern "C" __m256d _ZGVdN4v_exp(__m256d);
extern "C" __m256d _ZGVdN4v_log(__m256d);
#endif

/// e^x and log x lane by lane: glibc's vector math library where the build has it (within
/// 4 ulp; each lane's result depends on that lane's input only), else std::exp and std::log.
inline Lanes exp(Lanes x) {
#if defined(__AVX2__) && defined(SPHDROP_LIBMVEC)
  return Lanes(reinterpret_cast<Lanes::Reals>(_ZGVdN4v_exp(reinterpret_cast<__m256d>(x.v))));
#else
  return Lanes::of(std::exp(x[0]), std::exp(x[1]), std::exp(x[2]), std::exp(x[3]));
#endif
}
inline Lanes log(Lanes x) {
#if defined(__AVX2__) && defined(SPHDROP_LIBMVEC)
  return Lanes(reinterpret_cast<Lanes::Reals>(_ZGVdN4v_log(reinterpret_cast<__m256d>(x.v))));
#else
  return Lanes::of(std::log(x[0]), std::log(x[1]), std::log(x[2]), std::log(x[3]));
#endif
}

/// x with lane i moved to lane (i + k) mod 4 (k < 4).
inline Lanes rotated(Lanes x, unsigned k) {
#if defined(__AVX2__)
  alignas(32) static constexpr std::int32_t pick[4][8] = {{0, 1, 2, 3, 4, 5, 6, 7},
                                                          {6, 7, 0, 1, 2, 3, 4, 5},
                                                          {4, 5, 6, 7, 0, 1, 2, 3},
                                                          {2, 3, 4, 5, 6, 7, 0, 1}};
  const __m256i index = _mm256_load_si256(reinterpret_cast<const __m256i*>(pick[k]));
  return Lanes(reinterpret_cast<Lanes::Reals>(
      _mm256_permutevar8x32_epi32(reinterpret_cast<__m256i>(x.v), index)));
#else
  return Lanes::of(x[(4 - k) & 3], x[(5 - k) & 3], x[(6 - k) & 3], x[(7 - k) & 3]);
#endif
}

/// The lanes i set in `bits` (bit i for lane i), in lane order, stored at at[0, popcount):
/// one permutation and one 32-byte store, so at[0, 4) must be writable (the slots past the
/// count get the other lanes).
inline unsigned store_selected(double* at, Lanes x, unsigned bits) {
#if defined(__AVX2__)
  // for each mask, the 32-bit halves of the set lanes first, then those of lane 3
  alignas(32) static constexpr std::int32_t pack[16][8] = {
      {6, 7, 6, 7, 6, 7, 6, 7}, {0, 1, 6, 7, 6, 7, 6, 7}, {2, 3, 6, 7, 6, 7, 6, 7},
      {0, 1, 2, 3, 6, 7, 6, 7}, {4, 5, 6, 7, 6, 7, 6, 7}, {0, 1, 4, 5, 6, 7, 6, 7},
      {2, 3, 4, 5, 6, 7, 6, 7}, {0, 1, 2, 3, 4, 5, 6, 7}, {6, 7, 6, 7, 6, 7, 6, 7},
      {0, 1, 6, 7, 6, 7, 6, 7}, {2, 3, 6, 7, 6, 7, 6, 7}, {0, 1, 2, 3, 6, 7, 6, 7},
      {4, 5, 6, 7, 6, 7, 6, 7}, {0, 1, 4, 5, 6, 7, 6, 7}, {2, 3, 4, 5, 6, 7, 6, 7},
      {0, 1, 2, 3, 4, 5, 6, 7}};
  const __m256i index = _mm256_load_si256(reinterpret_cast<const __m256i*>(pack[bits & 15u]));
  Lanes::Reals packed = reinterpret_cast<Lanes::Reals>(
      _mm256_permutevar8x32_epi32(reinterpret_cast<__m256i>(x.v), index));
  std::memcpy(at, &packed, sizeof(packed));
  return static_cast<unsigned>(__builtin_popcount(bits & 15u));
#else
  unsigned k = 0;
  for (int i = 0; i < Lanes::width; ++i) {
    at[k] = x[i];
    k += (bits >> i) & 1u;
  }
  return k;
#endif
}

/// a b + c with one rounding, lane by lane.
inline Lanes fma(Lanes a, Lanes b, Lanes c) {
#if defined(__FMA__)
  return Lanes(reinterpret_cast<Lanes::Reals>(_mm256_fmadd_pd(
      reinterpret_cast<__m256d>(a.v), reinterpret_cast<__m256d>(b.v), reinterpret_cast<__m256d>(c.v))));
#else
  return Lanes::of(std::fma(a[0], b[0], c[0]), std::fma(a[1], b[1], c[1]),
                   std::fma(a[2], b[2], c[2]), std::fma(a[3], b[3], c[3]));
#endif
}

/// The sum of the four lanes, (x0 + x1) + (x2 + x3).
inline double sum(Lanes x) { return (x[0] + x[1]) + (x[2] + x[3]); }

}  // namespace sphdrop
