// final_state on a short run's checkpoint: the measurements are there and agree with the
// diagnostics of the same state.
#include "core/analysis/final_state.h"
#include "core/run/run_driver.h"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace sphdrop;

TEST_CASE("final_state measures a run's last checkpoint", "[analysis]") {
  const auto dir = std::filesystem::temp_directory_path() / "sphdrop-test-final-state";
  std::filesystem::remove_all(dir);
  const RunConfig cfg = RunConfig::from_json({{"initial", {{"lattice", {16, 16}}}},
                                              {"time", {{"steps", 200}}},
                                              {"output", {{"frames", false}}}});
  REQUIRE(run_simulation(cfg, dir, {}).status == RunStatus::Completed);
  const auto j = analysis::final_state(cfg, dir / "checkpoint.bin", 0.25 * 0.75);
  CHECK(j["particles"] == 256);
  CHECK(j["step"] == 200);
  // a 16 x 16 square of spacing 0.75 pulling together: R ~ sqrt(256 * 0.5625 / pi) = 6.8
  CHECK(j["radius_equivalent"].get<double>() == Approx(6.8).epsilon(0.1));
  CHECK(j["core"]["particles"].get<int>() > 20);
  CHECK(j["core"]["rho_mean"].get<double>() > 1.5);
  CHECK(j["coexistence"]["rho_liquid"].get<double>() > 1.7);
  CHECK(j["surface_tension"]["laplace_virial"].is_number());
  CHECK_THROWS(analysis::final_state(cfg, dir / "missing.bin", 0.2));
}
