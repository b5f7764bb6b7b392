// The SIMD lanes of core/lanes.h against the same arithmetic lane by lane. Built twice: as
// test_core_lanes with the engine's instruction set (AVX2 and FMA in a Release build), and as
// test_core_lanes_generic without any -march (SSE2), which compiles the portable branches of
// lanes.h; both must give the same results (exp and log to within 4 ulp: the engine's build
// takes them from glibc's libmvec, the generic one from std::exp and std::log).
#include "core/lanes.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

using namespace sphdrop;

namespace {
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

TEST_CASE("lanes: arithmetic, sqrt and fma give each lane's own result", "[lanes]") {
  const Lanes a = Lanes::of(1.0 / 3.0, 2.5, -7.25, 1e-300);
  const Lanes b = Lanes::of(3.0, 1.0 / 7.0, 0.1, 1e300);
  const Lanes c = Lanes::of(-1.0, 1e-17, 2.0, -1.0);
  const Lanes r2 = Lanes::of(4.0, 2.0, 1e-20, 0.0);
  const Lanes sum_ab = a + b, product = a * b, ratio = a / b, root = sqrt(r2), fused = fma(a, b, c);
  for (int i = 0; i < 4; ++i) {
    CAPTURE(i);
    CHECK(same_bits(sum_ab[i], a[i] + b[i]));
    CHECK(same_bits(product[i], a[i] * b[i]));
    CHECK(same_bits(ratio[i], a[i] / b[i]));
    CHECK(same_bits(root[i], std::sqrt(r2[i])));
    CHECK(same_bits(fused[i], std::fma(a[i], b[i], c[i])));  // one rounding, not two
  }
  // the fused and the unfused results differ here, so the check above can tell them apart
  CHECK_FALSE(same_bits(std::fma(a[0], b[0], c[0]), a[0] * b[0] + c[0]));
  const Lanes broadcast = 2.0 * a - 1.0;
  CHECK(same_bits(broadcast[1], 2.0 * a[1] - 1.0));
}

TEST_CASE("lanes: masks, rotation and the sum of the lanes", "[lanes]") {
  const Lanes x = Lanes::of(1.0, 2.0, 3.0, 4.0);
  for (unsigned k = 0; k < 4; ++k) {
    const Lanes r = rotated(x, k);
    for (int i = 0; i < 4; ++i) CHECK(r[(i + static_cast<int>(k)) % 4] == x[i]);
  }
  for (int count = 0; count <= 4; ++count)
    CHECK(LaneMask::first(count).to_bits() == (1u << count) - 1);
  const LaneMask below = Lanes::of(0.0, 5.0, -1.0, 5.0) < Lanes(1.0);
  CHECK(below.to_bits() == 0b0101u);
  CHECK((below & LaneMask::first(2)).to_bits() == 0b0001u);
  const Lanes m = masked(Lanes::of(1.0, 2.0, std::nan(""), 4.0), below & LaneMask::first(2));
  CHECK((same_bits(m[0], 1.0) && same_bits(m[1], 0.0) && same_bits(m[2], 0.0) && same_bits(m[3], 0.0)));
  CHECK(sum(Lanes::of(1e16, 1.0, -1e16, 1.0)) == (1e16 + 1.0) + (-1e16 + 1.0));
  double stored[5] = {0, 0, 0, 0, 9};
  (Lanes::load(stored) + x).store(stored);
  CHECK((stored[0] == 1.0 && stored[3] == 4.0 && stored[4] == 9.0));
}

TEST_CASE("lanes: exp and log within 4 ulp of std::exp and std::log, each lane its own",
          "[lanes]") {
  // log: pilot densities from a sparse surface to a dense core and beyond; exp: their
  // exponents s (log rho_hat - log g) and wider
  double worst_log = 0.0, worst_exp = 0.0;
  for (double x = 1e-3; x < 1e3; x *= 1.013) {
    const Lanes xs = Lanes::of(x, 1.5 * x, 0.75 * x, 3.0 * x), ls = log(xs);
    const Lanes args = Lanes::of(std::log(x), -std::log(x), 0.1 * std::log(x), 0.0);
    const Lanes es = exp(args);
    for (int i = 0; i < 4; ++i) {
      const double want_log = std::log(xs[i]);
      if (want_log != 0.0)
        worst_log = std::max(worst_log, std::abs(ls[i] - want_log) / std::abs(want_log));
      const double want_exp = std::exp(args[i]);
      worst_exp = std::max(worst_exp, std::abs(es[i] - want_exp) / want_exp);
    }
  }
  CHECK(worst_log < 4 * 2.2e-16);
  CHECK(worst_exp < 4 * 2.2e-16);
  CHECK(exp(Lanes(0.0))[2] == 1.0);
  CHECK(log(Lanes(1.0))[3] == 0.0);
  // a lane's result depends on its input only, not on the lane or its neighbours: the
  // engine's results do not depend on how particles fall into groups of four
  const double v = 0.8137;
  const Lanes in_0 = Lanes::of(v, 2.0, 3.0, 4.0), in_3 = Lanes::of(-9.0, 0.5, 7.0, v);
  CHECK(same_bits(exp(in_0)[0], exp(in_3)[3]));
  CHECK(same_bits(log(in_0)[0], log(Lanes::of(5.0, 1e-3, 11.0, v))[3]));
}

TEST_CASE("lanes: store_selected packs the chosen lanes in lane order", "[lanes]") {
  const Lanes x = Lanes::of(10.0, 11.0, 12.0, 13.0);
  for (unsigned bits = 0; bits < 16; ++bits) {
    CAPTURE(bits);
    double out[4] = {-1.0, -1.0, -1.0, -1.0};
    const unsigned k = store_selected(out, x, bits);
    std::vector<double> want;
    for (int i = 0; i < 4; ++i)
      if ((bits >> i) & 1u) want.push_back(x[i]);
    REQUIRE(k == want.size());
    for (unsigned i = 0; i < k; ++i) CHECK(out[i] == want[i]);
  }
}
