// Colour maps: the end colours published for matplotlib's maps, clamping, monotonic lightness.
#include "render/colormap.h"

#include <catch2/catch.hpp>

using sphdrop::render::Colormap;
using sphdrop::render::Rgb;

namespace {
// Published hex ends (matplotlib documentation / BIDS colormap): lo, hi.
struct Ends {
  const char* name;
  Rgb lo, hi;
};
const Ends kEnds[] = {{"viridis", {0x44, 0x01, 0x54}, {0xfd, 0xe7, 0x25}},
                      {"magma", {0x00, 0x00, 0x04}, {0xfc, 0xfd, 0xbf}},
                      {"inferno", {0x00, 0x00, 0x04}, {0xfc, 0xff, 0xa4}},
                      {"plasma", {0x0d, 0x08, 0x87}, {0xf0, 0xf9, 0x21}}};

double luminance(Rgb c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }
}  // namespace

TEST_CASE("colour-map ends match the published colours", "[colormap]") {
  for (const auto& e : kEnds) {
    INFO(e.name);
    const Colormap map = Colormap::named(e.name);
    CHECK(map.at(0.0) == e.lo);
    CHECK(map.at(1.0) == e.hi);
    CHECK(map.at(-3.0) == e.lo);  // clamped
    CHECK(map.at(7.0) == e.hi);
    CHECK(map.at(5.0, 2.0, 5.0) == e.hi);
    CHECK(map.at(2.0, 2.0, 5.0) == e.lo);
  }
}

TEST_CASE("colour maps brighten monotonically", "[colormap]") {
  for (const auto& name : Colormap::names()) {
    INFO(name);
    const Colormap map = Colormap::named(name);
    for (int i = 1; i <= 64; ++i) CHECK(luminance(map.at(i / 64.0)) >= luminance(map.at((i - 1) / 64.0)) - 1.0);
  }
  // viridis mid-point (matplotlib: #21918c)
  const Rgb mid = Colormap::named("viridis").at(0.5);
  CHECK(std::abs(mid.r - 0x21) <= 1);
  CHECK(std::abs(mid.g - 0x91) <= 1);
  CHECK(std::abs(mid.b - 0x8c) <= 1);
}

TEST_CASE("an unknown colour map is rejected with the choices", "[colormap]") {
  CHECK_THROWS_WITH(Colormap::named("jet"), Catch::Contains("'jet'") && Catch::Contains("viridis"));
}
