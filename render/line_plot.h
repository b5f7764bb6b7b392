// Line plots on the CPU: one or more series against a shared x axis in a panel with axes,
// a linear or logarithmic y axis and a legend. Used for energy.png and shape.png.
#pragma once

#include "render/axes.h"
#include "render/font.h"
#include "render/image.h"

#include <string>
#include <vector>

namespace sphdrop::render {

struct Series {
  std::string label;
  std::vector<double> x, y;  // non-finite points (and y <= 0 on a log axis) break the line
  Rgb colour = kBlack;
};

struct Panel {
  PixelRect rect;  // the plotting area inside the axes
  AxisSpec x, y;
  std::vector<Series> series;
  bool legend = true;
};

/// A range covering the finite values of the series (positive ones for log axes), padded by
/// 5 % (linear) or to whole decades (log). Degenerate data gets a unit-wide range.
AxisSpec fit_axis(const std::vector<const std::vector<double>*>& values, bool log, std::string name);

/// An anti-aliased polyline of `width` pixels through (px[i], py[i]), clipped to `clip`;
/// non-finite points break it.
void draw_polyline(Image& image, const std::vector<double>& px, const std::vector<double>& py,
                   double width, Rgb colour, const PixelRect& clip);

/// Axes, series and legend (top-right corner of the panel).
void draw_panel(Image& image, Font& font, const Panel& panel, const AxesStyle& style);

/// Tableau-like distinguishable line colours.
Rgb series_colour(int index);

}  // namespace sphdrop::render
