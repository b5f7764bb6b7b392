// Line plots: polylines land where the axes say, log axes, fitted ranges.
#include "render/line_plot.h"

#include "support.h"

#include <catch2/catch.hpp>

using namespace sphdrop::render;

TEST_CASE("a polyline covers the pixels along it and nothing far away", "[plot]") {
  Image image(100, 50);
  draw_polyline(image, {10.0, 90.0}, {20.5, 20.5}, 2.0, kBlack, {0, 0, 100, 50});
  CHECK(image.at(50, 20) == kBlack);
  CHECK(image.at(50, 19) != kWhite);
  CHECK(image.at(50, 23) == kWhite);
  CHECK(image.at(5, 20) == kWhite);
  Image broken(100, 50);
  draw_polyline(broken, {10.0, 50.0, NAN, 60.0, 90.0}, {10.5, 10.5, 0.0, 30.5, 30.5}, 2.0, kBlack,
                {0, 0, 100, 50});
  CHECK(broken.at(30, 10) == kBlack);
  CHECK(broken.at(75, 30) == kBlack);
  CHECK(broken.at(55, 20) == kWhite);  // no segment across the gap
  Image clipped(100, 50);
  draw_polyline(clipped, {0.0, 100.0}, {25.5, 25.5}, 2.0, kBlack, {20, 0, 60, 50});
  CHECK(clipped.at(10, 25) == kWhite);
  CHECK(clipped.at(50, 25) == kBlack);
}

TEST_CASE("panel series land at their axis positions (linear and log)", "[plot]") {
  Font font;
  Image image(600, 400);
  RasterCanvas canvas(image, font);
  Panel panel;
  panel.rect = {80, 20, 500, 300};
  panel.x = {0, 10, false, "t"};
  panel.y = {1e-3, 1e1, true, "E"};
  panel.series = {{"kinetic", {0, 10}, {1e-2, 1e-2}, {200, 0, 0}}};
  panel.legend = false;
  draw_panel(canvas, panel, AxesStyle{});
  // 1e-2 is one quarter up a 4-decade axis.
  const int row = 20 + static_cast<int>(300 * 0.75);
  CHECK(sphdrop::test::colour_distance(image.at(330, row), {200, 0, 0}) < 60);
  CHECK(image.at(330, row - 10) == kWhite);
  CHECK(image.at(330, row + 10) == kWhite);
}

TEST_CASE("fitted ranges cover the data", "[plot]") {
  const std::vector<double> a{1, 2, 3}, b{-5, 0, NAN};
  const AxisSpec linear = fit_axis({&a, &b}, false, "E");
  CHECK(linear.lo < -5);
  CHECK(linear.hi > 3);
  const std::vector<double> k{0.0, 2e-4, 3.0, -1.0};
  const AxisSpec log = fit_axis({&k}, true, "K");
  CHECK(log.lo == Approx(1e-4));
  CHECK(log.hi == Approx(10));
  const std::vector<double> flat{2, 2};
  const AxisSpec f = fit_axis({&flat}, false, "a/b");
  CHECK(f.lo < 2);
  CHECK(f.hi > 2);
}
