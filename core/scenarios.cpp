#include "core/scenarios.h"

#include <cmath>

namespace sphdrop {

template <int D>
Particles<D> make_lattice(const InitialOptions& in) {
  std::size_t n = 1;
  for (int d = 0; d < D; ++d) n *= static_cast<std::size_t>(in.lattice[d]);
  Particles<D> p;
  p.resize(n);
  for (std::size_t a = 0; a < n; ++a) {
    std::size_t rem = a;
    for (int d = 0; d < D; ++d) {
      const int side = in.lattice[d];
      const std::size_t i = rem % side;
      rem /= side;
      p.x[a][d] = (static_cast<double>(i) - 0.5 * (side - 1)) * in.spacing;
    }
    p.m[a] = in.mass;
    p.id[a] = static_cast<std::int64_t>(a);
  }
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
