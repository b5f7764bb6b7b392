// Frame layout: the plot, title band and colour bar inside the canvas, in their places.
#include "render/frame_layout.h"

#include <catch2/catch.hpp>

using namespace sphdrop::render;

TEST_CASE("frame layout puts title above, colour bar right of the plot", "[layout]") {
  const ViewBox square{-10, 10, -10, 10};
  const FrameLayout paper = layout_frame(800, 800, square, false);
  REQUIRE(paper.decorated);
  CHECK(paper.plot.w == paper.plot.h);
  CHECK(paper.plot.w > 600);
  CHECK(paper.colour_bar.empty());
  CHECK(paper.title.bottom() <= paper.plot.y);
  CHECK(paper.plot.x > 3 * paper.font_px);                 // room for y labels
  CHECK(800 - paper.plot.bottom() > 2 * paper.font_px);    // room for x labels
  const FrameLayout field = layout_frame(800, 800, square, true);
  REQUIRE_FALSE(field.colour_bar.empty());
  CHECK(field.colour_bar.x > field.plot.right());
  CHECK(field.colour_bar.y == field.plot.y);
  CHECK(field.colour_bar.h == field.plot.h);
  CHECK(field.colour_bar.right() + 4 * field.font_px <= 800);
}

TEST_CASE("tiny canvases drop the decorations but keep the discs", "[layout]") {
  const FrameLayout tiny = layout_frame(16, 16, {0, 1, 0, 1}, true);
  CHECK_FALSE(tiny.decorated);
  CHECK(tiny.plot.w == 16);
  CHECK(tiny.plot.h == 16);
}
