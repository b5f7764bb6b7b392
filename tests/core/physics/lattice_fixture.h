// The paper's 30 x 30 formation lattice (spacing 0.75, m = 1, T0 = 0.2) for a given kernel.
#pragma once

#include "core/scenarios.h"
#include "core/simulation.h"

#include <memory>

namespace sphdrop::testing {

inline PhysicsParams paper_params(double dilation, double k, double eps) {
  PhysicsParams p = default_physics_params();
  p.h0 = dilation * 0.75;
  p.adke_k = k;
  p.adke_eps = eps;
  p.neighbor_skin = 0.2;
  return p;
}

inline InitialOptions lattice_options(int nx, int ny, int nz = 0) {
  InitialOptions in = RunConfig::defaults().initial;
  in.lattice = nz ? std::vector<int>{nx, ny, nz} : std::vector<int>{nx, ny};
  return in;
}

template <int D = 2>
std::unique_ptr<Simulation<D>> paper_lattice(const PhysicsParams& params, int side = 30) {
  auto sim = std::make_unique<Simulation<D>>(
      params, make_lattice<D>(D == 2 ? lattice_options(side, side)
                                     : lattice_options(side, side, side)));
  sim->set_uniform_temperature(0.2);
  return sim;
}

// indices in the 30 x 30 lattice (a = i + 30 j)
constexpr std::size_t kCentre = 14 + 30 * 14, kEdgeMid = 0 + 30 * 14, kCorner = 0;

}  // namespace sphdrop::testing
