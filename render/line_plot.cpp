#include "render/line_plot.h"

#include "render/ticks.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sphdrop::render {

Rgb series_colour(int index) {
  static constexpr Rgb palette[] = {{31, 119, 180}, {214, 39, 40}, {44, 160, 44},
                                    {0, 0, 0},      {148, 103, 189}, {255, 127, 14}};
  return palette[static_cast<size_t>(index) % (sizeof palette / sizeof palette[0])];
}

AxisSpec fit_axis(const std::vector<const std::vector<double>*>& values, bool log, std::string name) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto* list : values)
    for (double v : *list)
      if (std::isfinite(v) && (!log || v > 0)) lo = std::min(lo, v), hi = std::max(hi, v);
  AxisSpec axis;
  axis.log = log;
  axis.name = std::move(name);
  if (!(lo <= hi)) {  // nothing to show
    axis.lo = log ? 0.1 : 0.0;
    axis.hi = log ? 10.0 : 1.0;
    return axis;
  }
  if (log) {
    axis.lo = std::pow(10.0, std::floor(std::log10(lo) + 1e-12));
    axis.hi = std::pow(10.0, std::ceil(std::log10(hi) - 1e-12));
    if (axis.hi <= axis.lo) axis.hi = axis.lo * 10.0;
    return axis;
  }
  double pad = 0.05 * (hi - lo);
  if (!(pad > 1e-12 * std::max(1.0, std::fabs(hi)))) pad = std::max(0.5, 0.05 * std::fabs(hi));
  axis.lo = lo - pad;
  axis.hi = hi + pad;
  return axis;
}

static void draw_legend(Canvas& canvas, const Panel& panel, const AxesStyle& style) {
  const int fs = style.font_px, line = 2 * fs, gap = fs / 2;
  int width = 0;
  for (const Series& s : panel.series) width = std::max(width, canvas.text_box(s.label, fs, 0, 0, {}).w);
  const int box_w = line + gap * 3 + width, row_h = fs + gap;
  const int box_h = static_cast<int>(panel.series.size()) * row_h + gap;
  const PixelRect box{panel.rect.right() - box_w - gap, panel.rect.y + gap, box_w, box_h};
  canvas.fill(box, kWhite);
  draw_frame(canvas, box, 1, {160, 160, 160});
  for (size_t i = 0; i < panel.series.size(); ++i) {
    const int cy = box.y + gap + static_cast<int>(i) * row_h + fs / 2;
    canvas.polyline({box.x + gap + 0.0, box.x + gap + line + 0.0}, {cy + 0.5, cy + 0.5}, 2.0,
                    panel.series[i].colour, box);
    canvas.text(panel.series[i].label, fs, box.x + 2 * gap + line, cy, {0.0, 0.5}, style.ink);
  }
}

void draw_panel(Canvas& canvas, const Panel& panel, const AxesStyle& style) {
  const PixelRect& r = panel.rect;
  for (const Series& s : panel.series) {
    std::vector<double> px(s.x.size()), py(s.y.size());
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const bool ok = std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && (!panel.y.log || s.y[i] > 0);
      px[i] = ok ? r.x + panel.x.fraction(s.x[i]) * r.w : NAN;
      py[i] = ok ? r.y + (1.0 - panel.y.fraction(s.y[i])) * r.h : NAN;
    }
    canvas.polyline(px, py, std::max(1.5, style.font_px / 9.0), s.colour, r);
  }
  draw_axes(canvas, r, panel.x, panel.y, style);
  if (panel.legend && !panel.series.empty()) draw_legend(canvas, panel, style);
}

}  // namespace sphdrop::render
