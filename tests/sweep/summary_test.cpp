// summary.csv: one row per point, read back with a CSV reader of our own (quotes honoured).
#include "sweep/summary.h"

#include "sweep_test_support.h"

#include <catch2/catch.hpp>

#include <fstream>

using namespace sphdrop;
using sweep::json;
namespace fs = std::filesystem;

TEST_CASE("CSV fields are quoted only when they must be", "[sweep]") {
  CHECK(sweep::csv_field("0.5") == "0.5");
  CHECK(sweep::csv_field("a, b") == "\"a, b\"");
  CHECK(sweep::csv_field("say \"x\"") == "\"say \"\"x\"\"\"");
  CHECK(sweep::csv_field("two\nlines") == "\"two\nlines\"");
}

TEST_CASE("a summary row per point: varied values, status, diagnostics, analysis", "[sweep]") {
  test::Scratch scratch("summary");
  const fs::path ok = scratch.path / "p01", failed = scratch.path / "p02";
  fs::create_directories(ok);
  fs::create_directories(failed);
  std::ofstream(ok / "run.json") << R"({"status": "successful", "config": {},
    "summary": {"particles": 900, "step": 130000, "time": 650.0, "radius": 12.5, "energy_rel_drift": 1e-5}})";
  std::ofstream(ok / "analysis.json") << R"({"history": {"ke_max": 3.25, "deformation": {"max_abs_deformation": 0.001}},
    "final_state": {"rings": {"count": 2}, "surface_tension": {"laplace_virial": 1.5}}})";
  std::ofstream(failed / "run.json") << R"({"status": "failed", "config": {},
    "failure": {"kind": "numerical", "reason": "h collapsed, at step 12 \"here\""}})";

  const json doc = {{"vary", {{"fluid.shear_viscosity", {0.5, 2}}, {"output.frame.style", {"paper"}}}}};
  const auto plan = sweep::plan_sweep(doc, 8);
  std::vector<sweep::PointResult> results = {sweep::read_point_result(ok, "p01"),
                                             sweep::read_point_result(failed, "p02")};
  const auto table = test::parse_csv(sweep::summary_csv(plan, results));
  REQUIRE(table.size() == 3);
  const auto& header = table[0];
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    REQUIRE(it != header.end());
    return static_cast<std::size_t>(it - header.begin());
  };
  for (const auto& row : table) CHECK(row.size() == header.size());
  CHECK(header.front() == "point");
  CHECK(header.back() == "message");
  CHECK(table[1][column("fluid.shear_viscosity")] == "0.5");
  CHECK(table[1][column("output.frame.style")] == "paper");
  CHECK(table[1][column("status")] == "successful");
  CHECK(table[1][column("time")] == "650.0");
  CHECK(table[1][column("radius")] == "12.5");
  CHECK(table[1][column("h_min")] == "");  // not in this run.json
  CHECK(table[1][column("ke_max")] == "3.25");
  CHECK(table[1][column("surface_rings")] == "2");
  CHECK(table[1][column("surface_tension_virial")] == "1.5");
  CHECK(table[1][column("oscillation_period")] == "");  // a formation run has no oscillation
  CHECK(table[2][column("fluid.shear_viscosity")] == "2");
  CHECK(table[2][column("status")] == "failed");
  CHECK(table[2][column("message")] == "h collapsed, at step 12 \"here\"");
  CHECK(table[2][column("ke_max")] == "");

  const auto missing = sweep::read_point_result(scratch.path / "p03", "p03");
  CHECK(missing.status == "missing");
  CHECK_THROWS_AS(sweep::summary_csv(plan, {missing}), std::invalid_argument);
}
