// The initial state of the formation lattice against the spec's derived values (V3-V7).
#include "core/diagnostics.h"
#include "lattice_fixture.h"

#include <catch2/catch.hpp>

#include <numeric>

using namespace sphdrop;
using namespace sphdrop::testing;

namespace {
double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}
}  // namespace

TEST_CASE("lattice summation densities with fixed kernels (V3)", "[lattice]") {
  struct Row { double dilation, centre, edge, corner, g; };
  for (const Row& r : {Row{3.0, 1.78299, 1.26991, 0.90276, 1.69511},
                       Row{4.0, 1.77890, 1.17267, 0.77215, 1.65533},
                       Row{5.0, 1.77827, 1.11558, 0.69931, 1.62092}}) {
    auto sim = paper_lattice(paper_params(r.dilation, 1.0, 0.0));
    const auto& p = sim->particles();
    CAPTURE(r.dilation);
    CHECK(p.rho[kCentre] == Approx(r.centre).epsilon(1e-5));
    CHECK(p.rho[kEdgeMid] == Approx(r.edge).epsilon(1e-5));
    CHECK(p.rho[kCorner] == Approx(r.corner).epsilon(1e-5));
    CHECK(sim->geometric_mean_pilot() == Approx(r.g).epsilon(1e-5));
    for (std::size_t a = 0; a < p.size(); ++a)  // fixed kernel: the density is the pilot one
      REQUIRE(p.rho[a] == Approx(p.rho_pilot[a]).epsilon(1e-13));
  }
  auto sim = paper_lattice(paper_params(3.0, 1.0, 0.0));
  // the spec rounds the mean to 1.70620; the sum gives 1.706181 (centre, edge, corner and g
  // agree to 1e-5)
  CHECK(mean(sim->particles().rho) == Approx(1.70620).epsilon(2e-5));
  // cohesive density, H = 2h = 4.5
  const auto& p = sim->particles();
  CHECK(p.rho_bar[kCentre] == Approx(1.77794).epsilon(1e-5));
  CHECK(p.rho_bar[kEdgeMid] == Approx(1.07763).epsilon(1e-5));
  CHECK(p.rho_bar[kCorner] == Approx(0.65280).epsilon(1e-5));
  CHECK(mean(p.rho_bar) == Approx(1.61355).epsilon(1e-5));
}

TEST_CASE("initial ADKE smoothing lengths (V4) and the surface/bulk ratio (V5)", "[lattice]") {
  struct Row { double D, k, eps, centre, edge, corner; };
  for (const Row& r : {Row{3, 0.9, 0.6, 1.965, 2.408, 2.955}, Row{4, 0.6, 0.8, 1.699, 2.372, 3.313},
                       Row{5, 0.5, 0.8, 1.741, 2.528, 3.673}}) {
    auto sim = paper_lattice(paper_params(r.D, r.k, r.eps));
    const auto& h = sim->particles().h;
    CAPTURE(r.D, r.k, r.eps);
    CHECK(h[kCentre] == Approx(r.centre).epsilon(6e-4));
    CHECK(h[kEdgeMid] == Approx(r.edge).epsilon(6e-4));
    CHECK(h[kCorner] == Approx(r.corner).epsilon(6e-4));
  }
  auto sim = paper_lattice(paper_params(3, 0.9, 0.6));
  const auto& p = sim->particles();
  CHECK(p.rho[kCentre] == Approx(1.7780).epsilon(1e-4));
  CHECK(p.rho[kEdgeMid] == Approx(1.2087).epsilon(1e-4));
  CHECK(p.rho[kCorner] == Approx(0.7564).epsilon(1e-4));
  CHECK(p.h[kCorner] / p.h[kCentre] == Approx(1.50).epsilon(5e-3));

  // the inverted sign makes surface kernels smaller than bulk ones
  auto params = paper_params(3, 0.9, 0.6);
  params.adke_inverted = true;
  auto inverted = paper_lattice(params);
  CHECK(inverted->particles().h[kCorner] < inverted->particles().h[kCentre]);
}

TEST_CASE("initial state: temperature, pressure split and total energy (V6, V7)", "[lattice]") {
  auto sim = paper_lattice(paper_params(3.0, 1.0, 0.0));
  const auto& p = sim->particles();
  for (double T : p.T) REQUIRE(T == Approx(0.2).epsilon(1e-12));
  CHECK(p.p[kCentre] == Approx(3.2864).epsilon(1e-4));
  CHECK(-2.0 * p.rho_bar[kCentre] * p.rho_bar[kCentre] == Approx(-6.3221).epsilon(1e-4));
  const Diagnostics d = measure(*sim);
  CHECK(d.e_total == Approx(-2724.38).epsilon(2e-6));
  CHECK(d.e_kinetic == 0.0);
  // stability inequality in the bulk, and the particles below the liquid spinodal (V6)
  const double rho0 = p.rho[kCentre];
  CHECK(2 * 2.0 * rho0 * (1 - 0.5 * rho0) * (1 - 0.5 * rho0) == Approx(0.0840).epsilon(2e-3));
  const long below = std::count_if(p.rho.begin(), p.rho.end(), [](double r) { return r < 1.6521; });
  CHECK(below == 120);
}

TEST_CASE("the Wendland C2 kernel's lattice density is the lattice's number density", "[lattice]") {
  // interior of a square lattice of spacing 0.75: 1/0.75^2 = 1.7778 per unit area (m = 1);
  // a kernel sum reproduces it to about 1 % at h = 3 spacings
  auto params = paper_params(3.0, 1.0, 0.0);
  params.kernel = "wendland_c2";
  auto sim = paper_lattice(params);
  CHECK(sim->particles().rho[kCentre] == Approx(1 / (0.75 * 0.75)).epsilon(0.01));
  CHECK(sim->particles().rho[kCorner] < 0.6 * sim->particles().rho[kCentre]);
}
