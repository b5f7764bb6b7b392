// Whole frames: disc and background colours per style, axes where the layout puts the plot,
// tick labels, axis names and the time label present, the colour bar with the map's ends.
#include "render/frame_painter.h"

#include "render/axes.h"
#include "render/colormap.h"
#include "render/osmesa_renderer.h"
#include "render/png_io.h"
#include "support.h"

#include <catch2/catch.hpp>

using namespace sphdrop;
using namespace sphdrop::render;
using test::ink;

namespace {

FrameData one_particle(double x, double y, double density) {
  FrameData f;
  f.time = 62.0;
  f.step = 12400;
  f.x = {x};
  f.y = {y};
  f.fields["density"] = {density};
  return f;
}

FrameSpec spec_for(bool field) {
  FrameSpec s;
  s.width = s.height = 400;
  s.field = field;
  s.radius = 1.0;
  s.view = {-10, 10, -10, 10};
  s.limits = {0.0, 2.0};
  return s;
}

struct Fixture {
  OsmesaRenderer renderer;
  Font font;
};

}  // namespace

TEST_CASE("paper style: a black disc on white at its place, axes around the plot", "[frame]") {
  Fixture f;
  const FrameSpec spec = spec_for(false);
  const Image image = paint_frame(f.renderer, f.font, spec, one_particle(5.0, -5.0, 1.0));
  const FrameLayout layout = layout_frame(400, 400, spec.view, false);
  const PixelRect& p = layout.plot;
  const PlotMapping m{spec.view, p};
  const int cx = static_cast<int>(m.px(5.0)), cy = static_cast<int>(m.py(-5.0));
  CHECK(image.at(cx, cy) == kBlack);
  // The quadrant holding the disc, without the inward ticks along its edges.
  const int tick = std::max(3, layout.font_px / 3) + 2;
  const auto disc = ink(image, {p.x + p.w / 2 + 2, p.y + p.h / 2 + 2, p.w / 2 - tick - 2, p.h / 2 - tick - 2}, kWhite);
  CHECK(disc.cx == Approx(m.px(5.0)).margin(0.3));
  CHECK(disc.cy == Approx(m.py(-5.0)).margin(0.3));
  CHECK(disc.weight == Approx(3.14159 * std::pow(m.pixels_per_unit_x(), 2)).epsilon(0.03));
  // Empty plot area is white, and the frame line runs one pixel outside the plot rectangle.
  const int between_ticks = p.y + p.h / 2 + p.h / 8;  // y = -2.5, halfway between ticks
  CHECK(image.at(p.x + 5, p.y + 5) == kWhite);
  CHECK(image.at(p.x, between_ticks) == kWhite);
  CHECK(image.at(p.x - 1, between_ticks) == kBlack);
  CHECK(image.at(p.right(), between_ticks) == kBlack);
  CHECK(image.at(p.x + p.w / 2 + p.w / 8, p.y - 1) == kBlack);
  CHECK(image.at(p.x + p.w / 2 + p.w / 8, p.bottom()) == kBlack);
  // Ticks on all four sides, pointing in: the one at 0 on each edge, two pixels inside.
  const PixelRect& q = p;
  const int mid_x = axis_pixel_x(q, 0.5), mid_y = axis_pixel_y(q, 0.5);
  CHECK(image.at(q.x + 2, mid_y) == kBlack);           // left
  CHECK(image.at(q.right() - 3, mid_y) == kBlack);     // right
  CHECK(image.at(mid_x, q.y + 2) == kBlack);           // top
  CHECK(image.at(mid_x, q.bottom() - 3) == kBlack);    // bottom
  CHECK(image.at(q.x + 2, between_ticks) == kWhite);   // no tick between
  // Corner of the canvas: background.
  CHECK(image.at(1, 1) == kWhite);
  CHECK(image.at(398, 398) == kWhite);
}

TEST_CASE("labels: tick numbers, axis names and the time label are drawn", "[frame]") {
  Fixture f;
  const FrameSpec spec = spec_for(false);
  const Image image = paint_frame(f.renderer, f.font, spec, one_particle(0, 0, 1));
  const FrameLayout layout = layout_frame(400, 400, spec.view, false);
  const PixelRect& p = layout.plot;
  const int fs = layout.font_px;
  // Below the plot: tick labels then the name "x"; left of it: labels and the name "y".
  const PixelRect below{p.x, p.bottom() + 2, p.w, 400 - p.bottom() - 2};
  const PixelRect left{0, p.y, p.x - 2, p.h};
  CHECK(ink(image, below, kWhite).count > 100);
  CHECK(ink(image, left, kWhite).count > 100);
  // Under the middle of the plot: the tick label "0", then below it the name "x" (two bands
  // of inked rows separated by blank ones; the one-pixel tick mark does not count).
  int bands = 0;
  bool inked_before = false;
  for (int y = p.bottom() + 2; y < 400; ++y) {
    const bool inked = ink(image, {p.x + p.w / 2 - fs, y, 2 * fs, 1}, kWhite).count > 1;
    if (inked && !inked_before) ++bands;
    inked_before = inked;
  }
  CHECK(bands == 2);
  // The title band holds "t = 62.0", left-aligned with the plot.
  CHECK(ink(image, layout.title, kWhite).count > 60);
  const PixelRect title_left{layout.title.x, layout.title.y, 6 * fs, layout.title.h};
  CHECK(ink(image, title_left, kWhite).count == ink(image, layout.title, kWhite).count);
  // A different time changes only the title band.
  FrameData later = one_particle(0, 0, 1);
  later.time = 130.5;
  const Image other = paint_frame(f.renderer, f.font, spec, later);
  const auto d = test::difference(image, other);
  CHECK(d.pixels > 0);
  for (int y = 0; y < 400; ++y)
    for (int x = 0; x < 400; ++x)
      if (image.at(x, y) != other.at(x, y)) REQUIRE(layout.title.contains(x, y));
}

TEST_CASE("field style: discs in the colour map, a colour bar with its ends", "[frame]") {
  Fixture f;
  for (const char* name : {"viridis", "magma"}) {
    INFO(name);
    FrameSpec spec = spec_for(true);
    spec.colormap = name;
    const Colormap map = Colormap::named(name);
    const FrameLayout layout = layout_frame(400, 400, spec.view, true);
    const PlotMapping m{spec.view, layout.plot};
    FrameData frame = one_particle(-3.0, 4.0, 1.5);  // 3/4 of the way from 0 to 2
    const Image image = paint_frame(f.renderer, f.font, spec, frame);
    CHECK(test::colour_distance(image.at(static_cast<int>(m.px(-3.0)), static_cast<int>(m.py(4.0))),
                                map.at(0.75)) <= 1);
    CHECK(image.at(layout.plot.x + 3, layout.plot.y + 3) == kWhite);
    const PixelRect& bar = layout.colour_bar;
    CHECK(test::colour_distance(image.at(bar.x + bar.w / 2, bar.y + 1), map.at(1.0)) <= 3);
    CHECK(test::colour_distance(image.at(bar.x + bar.w / 2, bar.bottom() - 2), map.at(0.0)) <= 3);
    CHECK(test::colour_distance(image.at(bar.x + bar.w / 2, bar.y + bar.h / 2), map.at(0.5)) <= 3);
    CHECK(image.at(bar.x - 1, bar.y + bar.h / 2) == kBlack);  // its frame
    // Tick labels and the name to the right of the bar.
    CHECK(ink(image, {bar.right() + 2, bar.y, 400 - bar.right() - 2, bar.h}, kWhite).count > 150);
    // Values beyond the limits take the end colours.
    frame.fields["density"] = {9.0};
    const Image clipped = paint_frame(f.renderer, f.font, spec, frame);
    CHECK(clipped.at(static_cast<int>(m.px(-3.0)), static_cast<int>(m.py(4.0))) == map.at(1.0));
  }
}

TEST_CASE("a frame asking for a field the snapshot lacks names the key", "[frame]") {
  Fixture f;
  FrameSpec spec = spec_for(true);
  spec.color_by = "pressure";
  CHECK_THROWS_WITH(paint_frame(f.renderer, f.font, spec, one_particle(0, 0, 1)),
                    Catch::StartsWith("output.frame.color_by") && Catch::Contains("density"));
  FrameData bad = one_particle(0, 0, 1);
  bad.fields["density"] = {1, 2};
  spec.color_by = "density";
  CHECK_THROWS_WITH(paint_frame(f.renderer, f.font, spec, bad), Catch::Contains("2 values for 1 particles"));
}

TEST_CASE("a 16 px frame still draws its discs", "[frame]") {
  Fixture f;
  FrameSpec spec = spec_for(false);
  spec.width = spec.height = 16;
  spec.radius = 3.0;
  const Image image = paint_frame(f.renderer, f.font, spec, one_particle(0, 0, 1));
  CHECK(image.at(8, 8) == kBlack);
  CHECK(image.at(0, 0) == kWhite);
}
