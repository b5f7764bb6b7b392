// The shape diagnostics of a drop beside its vapour (core/diagnostics.h): the liquid's moments
// are those of the drop alone, whatever the far particles do to every particle's moments.
#include "core/diagnostics.h"
#include "physics/lattice_fixture.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sphdrop;
using namespace sphdrop::testing;

namespace {

// 3-D lattices are spaced 0.85, not 0.75, to stay below the equation of state's density limit
constexpr double spacing(int D) { return D == 2 ? 0.75 : 0.85; }

/// A 20 x 20 (12^3) lattice stretched to a/b = 1.5 along y (x shrunk to keep the area).
template <int D>
Particles<D> stretched_lattice() {
  InitialOptions in = D == 2 ? lattice_options(20, 20) : lattice_options(12, 12, 12);
  in.spacing = spacing(D);
  Particles<D> p = make_lattice<D>(in);
  stretch(p, std::sqrt(1.5));  // x / s, y s
  return p;
}

/// The same particles and `extra` lone ones on the x axis, 60 to 60 + 6 (extra - 1) away from
/// the lattice: farther than any kernel reaches, so the lattice's densities do not change.
template <int D>
Particles<D> with_vapour(Particles<D> p, int extra) {
  const std::size_t n = p.size();
  p.resize(n + extra);
  for (int k = 0; k < extra; ++k) {
    p.x[n + k] = Particles<D>::Vec::Zero();
    p.x[n + k][0] = 60.0 + 6.0 * k;
    p.id[n + k] = static_cast<std::int64_t>(n + k);
  }
  return p;
}

template <int D>
void check_liquid_shape() {
  PhysicsParams params = paper_params(3.0, 1.0, 0.0);  // fixed kernel: h does not see the vapour
  params.h0 = 3.0 * spacing(D);
  Simulation<D> drop(params, stretched_lattice<D>());
  Simulation<D> beside(params, with_vapour(stretched_lattice<D>(), 12));
  drop.set_uniform_temperature(0.2);
  beside.set_uniform_temperature(0.2);
  const Diagnostics alone = measure(drop), both = measure(beside);
  const double n = static_cast<double>(drop.particles().size());

  // the lone particles (rho = m W(0) < rho_max / 4) are not liquid; every particle of the
  // lattice is, the 3-D cube's corners too (an eighth of a ball of neighbours: with half the
  // condensed mean density as the cut, as first written, they were not)
  CHECK(alone.liquid_fraction == 1.0);
  CHECK(both.liquid_fraction == Approx(n / (n + 12)).epsilon(1e-12));
  CHECK(alone.deformation_liquid == Approx(alone.deformation).epsilon(1e-12));
  // the liquid's shape is the drop's; every particle's is pulled along x by the vapour
  CHECK(both.deformation_liquid == Approx(alone.deformation_liquid).epsilon(1e-10));
  CHECK(both.aspect_ratio_liquid == Approx(alone.aspect_ratio_liquid).epsilon(1e-10));
  CHECK(both.radius_liquid == Approx(alone.radius_liquid).epsilon(1e-10));
  // the drop's moments: every particle's, to the bit, while none has left; without the far
  // ones when some have
  const DropMoments drop_alone = drop_moments(drop.particles(), alone);
  const DropMoments drop_beside = drop_moments(beside.particles(), both);
  CHECK(drop_alone.radius == alone.radius);
  CHECK(drop_alone.com == alone.com);
  CHECK(drop_alone.particles == drop.particles().size());
  CHECK(drop_beside.particles == drop.particles().size());
  CHECK(drop_beside.radius == Approx(alone.radius).epsilon(1e-10));
  CHECK(alone.deformation > 0.15);
  CHECK(both.deformation < 0);
  CHECK(both.radius > 1.5 * alone.radius);
}

}  // namespace

TEST_CASE("the liquid's shape ignores particles far from the drop", "[diagnostics]") {
  SECTION("2-D") { check_liquid_shape<2>(); }
  SECTION("3-D") { check_liquid_shape<3>(); }
}

TEST_CASE("the liquid density cut is a quarter of the condensed particles' mean density",
          "[diagnostics]") {
  // condensed: 1.8, 1.6, 1.0 (above 1.8 / 4); vapour 0.1, 0.3 below it
  CHECK(liquid_density_cut({1.8, 1.6, 1.0, 0.1, 0.3}, 1.8) == Approx(0.25 * 4.4 / 3));
  CHECK(liquid_density_cut({}, 0.0) == 0.0);
}
