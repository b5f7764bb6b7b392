// Raster primitives: rings at their radius, triangles filling their area, polylines only
// within their clip rectangle.
#include "render/raster.h"

#include "support.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sphdrop::render;
using sphdrop::test::ink;

TEST_CASE("a ring's ink lies on its radius and sums to its length", "[raster]") {
  Image image(200, 200);
  draw_rings(image, {{100.0, 100.0, 60.0}}, 2.0, kBlack, {0, 0, 200, 200});
  const auto stats = ink(image, {0, 0, 200, 200}, kWhite);
  CHECK(stats.weight == Approx(2.0 * 2 * 3.14159265 * 60).epsilon(0.03));  // width x circumference
  CHECK(stats.cx == Approx(100.0).margin(0.2));
  CHECK(stats.cy == Approx(100.0).margin(0.2));
  CHECK(image.at(160, 100) != kWhite);
  CHECK(image.at(100, 100) == kWhite);
  CHECK(image.at(157, 100) == kWhite);
  CHECK(image.at(163, 100) == kWhite);
}

TEST_CASE("triangles fill their area, either winding, clipped", "[raster]") {
  Image image(100, 100);
  fill_triangles(image, {{10, 10, 90, 10, 10, 90}, {90, 90, 90, 20, 20, 90}}, kBlack, {0, 0, 100, 100});
  // Two triangles of area 3200 and 2450 (they do not overlap).
  CHECK(ink(image, {0, 0, 100, 100}, kWhite).weight == Approx(3200 + 2450).epsilon(0.01));
  Image clipped(100, 100);
  fill_triangles(clipped, {{10, 10, 90, 10, 10, 90}}, kBlack, {0, 0, 50, 100});
  CHECK(ink(clipped, {50, 0, 50, 100}, kWhite).count == 0);
  CHECK(ink(clipped, {0, 0, 50, 100}, kWhite).weight > 1000);
}
