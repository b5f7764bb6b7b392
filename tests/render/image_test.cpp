// The raster: clipping of fill, blend and paste at the borders.
#include "render/image.h"

#include <catch2/catch.hpp>

using namespace sphdrop::render;

TEST_CASE("fill, blend and paste clip at the image border", "[image]") {
  Image image(10, 6, kWhite);
  image.fill({-5, -5, 8, 7}, kBlack);  // covers columns 0..2, rows 0..1
  CHECK(image.at(2, 1) == kBlack);
  CHECK(image.at(3, 1) == kWhite);
  CHECK(image.at(2, 2) == kWhite);
  image.blend(9, 5, kBlack, 0.5f);
  CHECK(image.at(9, 5) == Rgb{128, 128, 128});
  image.blend(10, 5, kBlack, 1.0f);  // outside: ignored
  Image patch(4, 4, {1, 2, 3});
  image.paste(patch, 8, 4);
  CHECK(image.at(9, 5) == Rgb{1, 2, 3});
  CHECK(image.at(7, 5) == kWhite);
  CHECK_THROWS_AS(image.at(10, 0), std::out_of_range);
  CHECK_THROWS_AS(Image(-1, 3), std::invalid_argument);
}
