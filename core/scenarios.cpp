#include "core/scenarios.h"

#include <algorithm>
#include <cmath>

namespace sphdrop {

namespace {

/// The first-axis indices [lo, hi) kept in one row of the lattice.
struct Row {
  long lo, hi;
};
/// u^2 with u = (2 i - (n - 1)) / n, the site's offset from the centre in half-sides.
double offset2(long i, int side) {
  const double u = (2.0 * static_cast<double>(i) - (side - 1)) / side;
  return u * u;
}
/// The row at the other indices `rest` (rest[d - 1] is i_d) that the shape keeps.
Row kept_row(const InitialOptions& in, const long* rest) {
  const int n0 = in.lattice[0];
  if (in.shape == LatticeShape::Square) return {0, n0};
  double left = 1.0;  // of sum_d u_d^2 <= 1, what the first axis may take
  for (std::size_t d = 1; d < in.lattice.size(); ++d) left -= offset2(rest[d - 1], in.lattice[d]);
  if (left < 0.0) return {0, 0};
  // |2 i - (n0 - 1)| <= n0 sqrt(left), on the integers
  const double half_width = 0.5 * n0 * std::sqrt(left), centre = 0.5 * (n0 - 1);
  const long lo = std::max(0L, static_cast<long>(std::ceil(centre - half_width)));
  const long hi = std::min<long>(n0, static_cast<long>(std::floor(centre + half_width)) + 1);
  return {lo, std::max(lo, hi)};
}

/// Calls f(rest, row) for every row of the lattice, the last index slowest.
template <class F>
void for_each_row(const InitialOptions& in, F&& f) {
  const std::size_t dims = in.lattice.size();
  long rest[2] = {0, 0};  // i_1 (and i_2 in 3-D)
  const long n1 = dims > 1 ? in.lattice[1] : 1, n2 = dims > 2 ? in.lattice[2] : 1;
  for (rest[1] = 0; rest[1] < n2; ++rest[1])
    for (rest[0] = 0; rest[0] < n1; ++rest[0]) f(rest, kept_row(in, rest));
}

}  // namespace

long lattice_site_count(const InitialOptions& in) {
  long n = 0;
  for_each_row(in, [&](const long*, Row row) { n += row.hi - row.lo; });
  return n;
}

template <int D>
Particles<D> make_lattice(const InitialOptions& in) {
  Particles<D> p;
  p.resize(static_cast<std::size_t>(lattice_site_count(in)));
  std::size_t a = 0;
  for_each_row(in, [&](const long* rest, Row row) {
    for (long i = row.lo; i < row.hi; ++i, ++a) {
      p.x[a][0] = (static_cast<double>(i) - 0.5 * (in.lattice[0] - 1)) * in.spacing;
      for (int d = 1; d < D; ++d)
        p.x[a][d] = (static_cast<double>(rest[d - 1]) - 0.5 * (in.lattice[d] - 1)) * in.spacing;
      p.m[a] = in.mass;
      p.id[a] = static_cast<std::int64_t>(a);
    }
  });
  return p;
}

template <int D>
void move_to_rest_frame(Particles<D>& p) {
  using Vec = typename Particles<D>::Vec;
  Vec com = Vec::Zero();
  double mass = 0;
  for (std::size_t a = 0; a < p.size(); ++a) {
    com += p.m[a] * p.x[a];
    mass += p.m[a];
  }
  com /= mass;
  for (std::size_t a = 0; a < p.size(); ++a) {
    p.x[a] -= com;
    p.v[a].setZero();
  }
}

template <int D>
void stretch(Particles<D>& p, double s) {
  for (auto& x : p.x) {
    x[0] /= s;
    x[1] *= s;
  }
}

template Particles<2> make_lattice<2>(const InitialOptions&);
template Particles<3> make_lattice<3>(const InitialOptions&);
template void move_to_rest_frame<2>(Particles<2>&);
template void move_to_rest_frame<3>(Particles<3>&);
template void stretch<2>(Particles<2>&, double);
template void stretch<3>(Particles<3>&, double);

}  // namespace sphdrop
