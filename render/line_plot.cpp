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

/// Distance from (x, y) to the segment (ax, ay)-(bx, by).
static double segment_distance(double x, double y, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay, length2 = dx * dx + dy * dy;
  double t = length2 > 0 ? ((x - ax) * dx + (y - ay) * dy) / length2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(x - (ax + t * dx), y - (ay + t * dy));
}

void draw_polyline(Image& image, const std::vector<double>& px, const std::vector<double>& py,
                   double width, Rgb colour, const PixelRect& clip) {
  const double half = 0.5 * width;
  const size_t n = std::min(px.size(), py.size());
  // Coverage per pixel is the maximum over the segments, blended once at the end, so joints
  // are not darkened by overlapping segment ends.
  std::vector<float> coverage(static_cast<size_t>(clip.w) * std::max(clip.h, 0), 0.0f);
  for (size_t i = 1; i < n; ++i) {
    const double ax = px[i - 1], ay = py[i - 1], bx = px[i], by = py[i];
    if (!std::isfinite(ax) || !std::isfinite(ay) || !std::isfinite(bx) || !std::isfinite(by)) continue;
    const int x0 = std::max(clip.x, static_cast<int>(std::floor(std::min(ax, bx) - half - 1)));
    const int x1 = std::min(clip.right() - 1, static_cast<int>(std::ceil(std::max(ax, bx) + half + 1)));
    const int y0 = std::max(clip.y, static_cast<int>(std::floor(std::min(ay, by) - half - 1)));
    const int y1 = std::min(clip.bottom() - 1, static_cast<int>(std::ceil(std::max(ay, by) + half + 1)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double d = segment_distance(x + 0.5, y + 0.5, ax, ay, bx, by);
        const float c = static_cast<float>(std::clamp(half + 0.5 - d, 0.0, 1.0));
        float& cell = coverage[static_cast<size_t>(y - clip.y) * clip.w + (x - clip.x)];
        cell = std::max(cell, c);
      }
  }
  for (int y = 0; y < clip.h; ++y)
    for (int x = 0; x < clip.w; ++x) {
      const float c = coverage[static_cast<size_t>(y) * clip.w + x];
      if (c > 0) image.blend(clip.x + x, clip.y + y, colour, c);
    }
}

static void draw_legend(Image& image, Font& font, const Panel& panel, const AxesStyle& style) {
  const int fs = style.font_px, line = 2 * fs, gap = fs / 2;
  int width = 0;
  for (const Series& s : panel.series) width = std::max(width, font.width(s.label, fs));
  const int box_w = line + gap * 3 + width, row_h = fs + gap;
  const int box_h = static_cast<int>(panel.series.size()) * row_h + gap;
  const PixelRect box{panel.rect.right() - box_w - gap, panel.rect.y + gap, box_w, box_h};
  image.fill(box, kWhite);
  draw_frame(image, box, 1, {160, 160, 160});
  for (size_t i = 0; i < panel.series.size(); ++i) {
    const int cy = box.y + gap + static_cast<int>(i) * row_h + fs / 2;
    draw_polyline(image, {box.x + gap + 0.0, box.x + gap + line + 0.0}, {cy + 0.5, cy + 0.5}, 2.0,
                  panel.series[i].colour, box);
    font.draw(image, panel.series[i].label, fs, box.x + 2 * gap + line, cy, {0.0, 0.5}, style.ink);
  }
}

void draw_panel(Image& image, Font& font, const Panel& panel, const AxesStyle& style) {
  const PixelRect& r = panel.rect;
  for (const Series& s : panel.series) {
    std::vector<double> px(s.x.size()), py(s.y.size());
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const bool ok = std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && (!panel.y.log || s.y[i] > 0);
      px[i] = ok ? r.x + panel.x.fraction(s.x[i]) * r.w : NAN;
      py[i] = ok ? r.y + (1.0 - panel.y.fraction(s.y[i])) * r.h : NAN;
    }
    draw_polyline(image, px, py, std::max(1.5, style.font_px / 9.0), s.colour, r);
  }
  draw_axes(image, font, r, panel.x, panel.y, style);
  if (panel.legend && !panel.series.empty()) draw_legend(image, font, panel, style);
}

}  // namespace sphdrop::render
