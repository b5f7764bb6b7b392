// energy.csv by column name.
#include "core/io/energy_table.h"

#include <catch2/catch.hpp>

#include <sstream>

using sphdrop::io::EnergyTable;

TEST_CASE("columns are found by header name, whatever their order", "[energy]") {
  std::istringstream in("time,step,e_total, e_kinetic\n0,0,-600,1e-3\n0.5,100,-600.5,nan\n");
  const EnergyTable t = EnergyTable::parse(in, "energy.csv");
  CHECK(t.rows() == 2);
  CHECK(t.column("e_total")[1] == -600.5);
  CHECK(t.column("step")[1] == 100);
  CHECK(t.column("e_kinetic")[0] == 1e-3);
  CHECK(std::isnan(t.column("e_kinetic")[1]));
  CHECK(t.has("time"));
  CHECK_FALSE(t.has("aspect_ratio"));
  CHECK_THROWS_WITH(t.column("aspect_ratio"), Catch::Contains("energy.csv") && Catch::Contains("aspect_ratio"));
}

TEST_CASE("a half-written last row is ignored, a bad row in the middle is named", "[energy]") {
  std::istringstream live("time,e_total\n0,1\n0.5,2\n1.0,");
  CHECK(EnergyTable::parse(live, "live.csv").rows() == 2);
  std::istringstream bad("time,e_total\n0,1\n0.5,x\n1,3\n");
  CHECK_THROWS_WITH(EnergyTable::parse(bad, "bad.csv"), Catch::Contains("bad.csv:3"));
  std::istringstream empty("");
  CHECK_THROWS_WITH(EnergyTable::parse(empty, "empty.csv"), Catch::Contains("no header"));
  CHECK_THROWS_WITH(EnergyTable::read("/nonexistent/energy.csv"), Catch::Contains("/nonexistent/energy.csv"));
}
