// View boxes: fitted square around the drop with a margin, equal-aspect fitting.
#include "render/view_box.h"

#include "support.h"

#include <catch2/catch.hpp>

using namespace sphdrop::render;

TEST_CASE("the fitted view is a square around the drop with a margin", "[view]") {
  const auto drop = sphdrop::test::synthetic_drop(20, 1.5, 0.0, 0, 3.0, -2.0);
  const ViewBox v = view_around(drop, 0.3, 0.25);
  CHECK(v.width() == Approx(v.height()));
  CHECK(0.5 * (v.xmin + v.xmax) == Approx(3.0).margin(0.2));
  CHECK(0.5 * (v.ymin + v.ymax) == Approx(-2.0).margin(0.2));
  const double x_extent = *std::max_element(drop.x.begin(), drop.x.end()) -
                          *std::min_element(drop.x.begin(), drop.x.end());
  CHECK(v.width() == Approx(x_extent * 1.25 + 0.6).epsilon(1e-9));
  sphdrop::FrameData empty;
  CHECK_THROWS_WITH(view_around(empty, 0.3), Catch::Contains("no finite particle"));
}

TEST_CASE("equal aspect: the rectangle keeps the view's proportions", "[view]") {
  const PixelRect r = fit_equal_aspect({10, 20, 400, 300}, {0, 2, 0, 1});
  CHECK(r.w == 400);
  CHECK(r.h == 200);
  CHECK(r.x == 10);
  CHECK(r.y == 70);
  const PlotMapping m{{0, 2, 0, 1}, r};
  CHECK(m.px(1.0) == Approx(210));
  CHECK(m.py(1.0) == Approx(70));
  CHECK(m.py(0.0) == Approx(270));
  CHECK(squared({0, 4, 0, 1}).height() == Approx(4));
}

TEST_CASE("a 3-D frame's view holds the ball around all its particles", "[view]") {
  // A cube of side 8: its slices through any turn or as a relaxed ball fit in the ball of its
  // corners, radius 4 sqrt(3).
  sphdrop::FrameData cube;
  cube.dimension = 3;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) cube.x.push_back(8.0 * i - 4), cube.y.push_back(8.0 * j - 4), cube.z.push_back(8.0 * k - 4);
  const auto box = sphdrop::render::view_around(cube, 0.5);
  CHECK(box.xmax == Approx(4 * std::sqrt(3.0) + 0.5));
  CHECK(box.ymin == Approx(-4 * std::sqrt(3.0) - 0.5));
  cube.z.clear();  // as a 2-D frame: the extent plus 25 %
  CHECK(sphdrop::render::view_around(cube, 0.5).xmax == Approx(5.5));
}
