#include "render/axes.h"

#include "render/ticks.h"

#include <algorithm>
#include <cmath>

namespace sphdrop::render {

double AxisSpec::fraction(double value) const {
  if (log) return (std::log10(value) - std::log10(lo)) / (std::log10(hi) - std::log10(lo));
  return (value - lo) / (hi - lo);
}

int axis_pixel_x(const PixelRect& plot, double fraction) {
  const int column = static_cast<int>(std::floor(plot.x + fraction * plot.w));
  return std::clamp(column, plot.x, plot.right() - 1);
}

int axis_pixel_y(const PixelRect& plot, double fraction) {
  const int row = static_cast<int>(std::floor(plot.y + (1.0 - fraction) * plot.h));
  return std::clamp(row, plot.y, plot.bottom() - 1);
}

void draw_frame(Canvas& canvas, const PixelRect& r, int line_px, Rgb ink) {
  const int t = std::max(line_px, 1);
  canvas.fill({r.x - t, r.y - t, r.w + 2 * t, t}, ink);     // top
  canvas.fill({r.x - t, r.bottom(), r.w + 2 * t, t}, ink);  // bottom
  canvas.fill({r.x - t, r.y, t, r.h}, ink);                 // left
  canvas.fill({r.right(), r.y, t, r.h}, ink);               // right
}

static std::vector<Tick> ticks_of(const AxisSpec& axis, int target) {
  return axis.log ? log_ticks(axis.lo, axis.hi) : linear_ticks(axis.lo, axis.hi, target);
}

static PixelRect grow(const PixelRect& a, const PixelRect& b) {
  if (a.empty()) return b;
  const int x0 = std::min(a.x, b.x), y0 = std::min(a.y, b.y);
  return {x0, y0, std::max(a.right(), b.right()) - x0, std::max(a.bottom(), b.bottom()) - y0};
}

AxesBoxes draw_axes(Canvas& canvas, const PixelRect& plot, const AxisSpec& x, const AxisSpec& y,
                    const AxesStyle& s) {
  AxesBoxes boxes;
  const int t = std::max(s.line_px, 1);
  draw_frame(canvas, plot, t, s.ink);
  const int gap = std::max(2, s.font_px / 4);
  const int below = plot.bottom() + t + gap / 2, left_of = plot.x - t - gap;
  for (const Tick& tick : ticks_of(x, s.target_ticks)) {
    const int column = axis_pixel_x(plot, x.fraction(tick.value));
    canvas.fill({column, plot.bottom() - s.tick_px, t, s.tick_px}, s.ink);  // bottom, inward
    canvas.fill({column, plot.y, t, s.tick_px}, s.ink);                     // top, inward
    boxes.x_labels = grow(boxes.x_labels,
                          canvas.text(tick.label, s.font_px, column, below, {0.5, 0.0}, s.ink));
  }
  for (const Tick& tick : ticks_of(y, s.target_ticks)) {
    const int row = axis_pixel_y(plot, y.fraction(tick.value));
    canvas.fill({plot.x, row, s.tick_px, t}, s.ink);                     // left, inward
    canvas.fill({plot.right() - s.tick_px, row, s.tick_px, t}, s.ink);  // right, inward
    boxes.y_labels = grow(boxes.y_labels,
                          canvas.text(tick.label, s.font_px, left_of, row, {1.0, 0.5}, s.ink));
  }
  const int name_top = std::max(boxes.x_labels.bottom(), below);
  if (!x.name.empty())
    boxes.x_name = canvas.text(x.name, s.font_px, plot.x + plot.w / 2, name_top + gap / 2,
                               {0.5, 0.0}, s.ink);
  const int left = std::min(boxes.y_labels.empty() ? plot.x : boxes.y_labels.x, left_of);
  if (!y.name.empty())
    boxes.y_name = canvas.text(y.name, s.font_px, left - gap, plot.y + plot.h / 2, {1.0, 0.5},
                               s.ink, true);
  return boxes;
}

}  // namespace sphdrop::render
