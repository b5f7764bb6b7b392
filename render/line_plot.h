// Line plots: one or more series against a shared x axis in a panel with axes, a linear or
// logarithmic y axis and a legend, on any Canvas. Used for the energy and shape plots.
#pragma once

#include "render/axes.h"
#include "render/canvas.h"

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

/// Axes, series and legend (top-right corner of the panel).
void draw_panel(Canvas& canvas, const Panel& panel, const AxesStyle& style);

/// Tableau-like distinguishable line colours.
Rgb series_colour(int index);

}  // namespace sphdrop::render
