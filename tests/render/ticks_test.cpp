// Tick values and labels.
#include "render/ticks.h"

#include <catch2/catch.hpp>

using namespace sphdrop::render;

namespace {
std::vector<std::string> labels(const std::vector<Tick>& ticks) {
  std::vector<std::string> out;
  for (const auto& t : ticks) out.push_back(t.label);
  return out;
}
const std::string kMinus = "\xE2\x88\x92";
}  // namespace

TEST_CASE("linear ticks fall on 1, 2, 5 x 10^k inside the range", "[ticks]") {
  CHECK(labels(linear_ticks(-16.6, 16.6, 6)) ==
        std::vector<std::string>{kMinus + "15", kMinus + "10", kMinus + "5", "0", "5", "10", "15"});
  CHECK(labels(linear_ticks(0.8, 1.2, 5)) == std::vector<std::string>{"0.8", "0.9", "1.0", "1.1", "1.2"});
  CHECK(labels(linear_ticks(0, 650, 6)) == std::vector<std::string>{"0", "100", "200", "300", "400", "500", "600"});
  for (const auto& t : linear_ticks(-3.7, 123.4, 7)) {
    CHECK(t.value >= -3.7);
    CHECK(t.value <= 123.4);
  }
  CHECK(nice_step(0, 1, 5) == Approx(0.2));
  CHECK(nice_step(0, 7e-4, 6) == Approx(1e-4));
  CHECK_THROWS(linear_ticks(1, 1));
}

TEST_CASE("log ticks are decades with superscript exponents", "[ticks]") {
  const auto ticks = log_ticks(1e-3, 10);
  REQUIRE(ticks.size() == 5);
  CHECK(ticks.front().value == Approx(1e-3));
  CHECK(ticks.front().label == "10\u207B\u00B3");
  CHECK(ticks.back().label == "10\u00B9");
  CHECK(log_ticks(1e-20, 1e20, 8).size() <= 9);
  CHECK_THROWS(log_ticks(0, 1));
}

TEST_CASE("time labels use as few decimals as the value needs", "[ticks]") {
  CHECK(format_time(62.0) == "62.0");
  CHECK(format_time(0.005) == "0.005");
  CHECK(format_time(650.25) == "650.25");
  CHECK(format_time(-1.5) == kMinus + "1.5");
  CHECK(format_tick(-0.0, 0.5) == "0.0");
}
