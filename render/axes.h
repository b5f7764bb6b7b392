// Axes around a plot rectangle: a frame one line width outside it, ticks on all four sides
// (pointing into the plot, as journals print them), numeric labels on the bottom and left
// edges, and axis names. Used by frames, slices and line plots, on any Canvas.
#pragma once

#include "render/canvas.h"

#include <string>

namespace sphdrop::render {

struct AxisSpec {
  double lo = 0.0, hi = 1.0;  // lo < hi (0 < lo for log axes)
  bool log = false;
  std::string name;
  /// Position of `value` along the axis: 0 at lo, 1 at hi.
  double fraction(double value) const;
};

struct AxesStyle {
  Rgb ink = kBlack;
  int font_px = 16;
  int tick_px = 6;
  int line_px = 1;
  int target_ticks = 6;
};

/// The column (x axis) or row (y axis) of the pixel holding axis position `fraction`.
int axis_pixel_x(const PixelRect& plot, double fraction);
int axis_pixel_y(const PixelRect& plot, double fraction);

/// Boxes the labels went into (for tests and for placing more text).
struct AxesBoxes {
  PixelRect x_labels, y_labels, x_name, y_name;
};

AxesBoxes draw_axes(Canvas& canvas, const PixelRect& plot, const AxisSpec& x, const AxisSpec& y,
                    const AxesStyle& style);

/// The frame alone: `line_px` wide, just outside `rect`.
void draw_frame(Canvas& canvas, const PixelRect& rect, int line_px, Rgb ink);

}  // namespace sphdrop::render
