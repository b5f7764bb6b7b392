#include "core/eos/van_der_waals.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sphdrop;

TEST_CASE("van der Waals critical point (V1)", "[eos]") {
  const VanDerWaals eos{2.0, 0.5, 1.0, 2};
  CHECK(eos.critical_density() == Approx(2.0 / 3.0));
  CHECK(eos.critical_temperature() == Approx(32.0 / 27.0));
  CHECK(eos.critical_pressure() == Approx(8.0 / 27.0));
  const double rc = 2.0 / 3.0, Tc = 32.0 / 27.0, d = 1e-4;
  CHECK(eos.pressure(rc, Tc) == Approx(8.0 / 27.0).epsilon(1e-12));
  // dp/drho = 0 and d2p/drho2 = 0 by finite differences of p alone
  const double p1 = (eos.pressure(rc + d, Tc) - eos.pressure(rc - d, Tc)) / (2 * d);
  const double p2 =
      (eos.pressure(rc + d, Tc) - 2 * eos.pressure(rc, Tc) + eos.pressure(rc - d, Tc)) / (d * d);
  CHECK(std::fabs(p1) < 1e-7);
  CHECK(std::fabs(p2) < 1e-4);
}

TEST_CASE("caloric equation round trip and pressure split", "[eos]") {
  const VanDerWaals eos{2.0, 0.5, 1.0, 2};
  const double U = eos.internal_energy(0.3, 1.7);
  CHECK(U == Approx(0.3 - 2.0 * 1.7));
  CHECK(eos.temperature(U, 1.7) == Approx(0.3));
  // V7: the lattice centre of the fixed kernel, rho = 1.78299, rho_bar = 1.77794, T = 0.2
  CHECK(eos.repulsive_pressure(1.78299, 0.2) == Approx(3.2864).epsilon(1e-4));
  CHECK(eos.cohesive_pressure(1.77794) == Approx(-6.3221).epsilon(1e-4));
}

TEST_CASE("zero-pressure liquid density is 1 + sqrt(1 - T)", "[eos]") {
  const VanDerWaals eos{2.0, 0.5, 1.0, 2};
  for (double T : {0.1, 0.2, 0.5}) CHECK(std::fabs(eos.pressure(1 + std::sqrt(1 - T), T)) < 1e-12);
}

TEST_CASE("coexistence by the Maxwell construction (V8)", "[eos]") {
  const VanDerWaals eos{2.0, 0.5, 1.0, 2};
  const auto c = coexistence(eos, 0.2);
  CHECK(c.rho_liquid == Approx(1.89443).epsilon(2e-5));
  CHECK(c.rho_vapour == Approx(7.8e-8).epsilon(0.05));
  CHECK(c.pressure == Approx(1.6e-8).epsilon(0.1));
  // equal pressure and chemical potential at the two densities
  CHECK(eos.pressure(c.rho_liquid, 0.2) == Approx(eos.pressure(c.rho_vapour, 0.2)).margin(1e-12));
  CHECK(eos.chemical_potential(c.rho_liquid, 0.2) ==
        Approx(eos.chemical_potential(c.rho_vapour, 0.2)).epsilon(1e-9));
  CHECK(coexistence(eos, 0.237).rho_liquid == Approx(1.8735).epsilon(1e-4));
  CHECK(coexistence(eos, 0.3).rho_liquid == Approx(1.8367).epsilon(1e-4));
  CHECK(coexistence(eos, 0.4).rho_liquid == Approx(1.7746).epsilon(1e-4));
  const auto s = spinodal(eos, 0.2);
  CHECK(s.rho_low == Approx(0.0527).epsilon(1e-3));
  CHECK(s.rho_high == Approx(1.6521).epsilon(1e-4));
  CHECK_THROWS(spinodal(eos, 1.3));
}
