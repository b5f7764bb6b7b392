#include "render/raster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sphdrop::render {
namespace {

/// Per-pixel coverage over a rectangle, blended into the image once at the end.
class Coverage {
 public:
  explicit Coverage(const PixelRect& area) : area_(area) {
    if (!area_.empty()) cells_.assign(static_cast<size_t>(area_.w) * area_.h, 0.0f);
  }
  const PixelRect& area() const { return area_; }
  void mark(int x, int y, double c) {
    float& cell = cells_[static_cast<size_t>(y - area_.y) * area_.w + (x - area_.x)];
    cell = std::max(cell, static_cast<float>(c));
  }
  void blend_into(Image& image, Rgb colour) const {
    for (int y = 0; y < area_.h; ++y)
      for (int x = 0; x < area_.w; ++x) {
        const float c = cells_[static_cast<size_t>(y) * area_.w + x];
        if (c > 0) image.blend(area_.x + x, area_.y + y, colour, c);
      }
  }

 private:
  PixelRect area_;
  std::vector<float> cells_;
};

/// Pixel bounds [x0, x1] x [y0, y1] of a box grown by `pad`, inside `clip` and the image.
struct Span {
  int x0, x1, y0, y1;
  bool empty() const { return x0 > x1 || y0 > y1; }
};

PixelRect inside(const PixelRect& clip, const Image& image) {
  const int x0 = std::max(clip.x, 0), y0 = std::max(clip.y, 0);
  const int x1 = std::min(clip.right(), image.width()), y1 = std::min(clip.bottom(), image.height());
  return {x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0)};
}

Span span(double xmin, double xmax, double ymin, double ymax, double pad, const PixelRect& clip) {
  return {std::max(clip.x, static_cast<int>(std::floor(xmin - pad))),
          std::min(clip.right() - 1, static_cast<int>(std::ceil(xmax + pad))),
          std::max(clip.y, static_cast<int>(std::floor(ymin - pad))),
          std::min(clip.bottom() - 1, static_cast<int>(std::ceil(ymax + pad)))};
}

/// The smallest rectangle holding all spans (an empty one when none).
PixelRect bounds(const std::vector<Span>& spans) {
  int x0 = std::numeric_limits<int>::max(), y0 = x0, x1 = std::numeric_limits<int>::min(), y1 = x1;
  for (const Span& s : spans) {
    if (s.empty()) continue;
    x0 = std::min(x0, s.x0), x1 = std::max(x1, s.x1), y0 = std::min(y0, s.y0), y1 = std::max(y1, s.y1);
  }
  if (x0 > x1) return {};
  return {x0, y0, x1 - x0 + 1, y1 - y0 + 1};
}

/// Distance from (x, y) to the segment (ax, ay)-(bx, by).
double segment_distance(double x, double y, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay, length2 = dx * dx + dy * dy;
  double t = length2 > 0 ? ((x - ax) * dx + (y - ay) * dy) / length2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(x - (ax + t * dx), y - (ay + t * dy));
}

bool finite(double a, double b) { return std::isfinite(a) && std::isfinite(b); }

}  // namespace

void draw_polyline(Image& image, const std::vector<double>& px, const std::vector<double>& py,
                   double width, Rgb colour, const PixelRect& clip_rect) {
  const PixelRect clip = inside(clip_rect, image);
  if (clip.empty()) return;
  const double half = 0.5 * width;
  const size_t n = std::min(px.size(), py.size());
  std::vector<Span> spans;
  for (size_t i = 1; i < n; ++i) {
    if (!finite(px[i - 1], py[i - 1]) || !finite(px[i], py[i])) {
      spans.push_back({1, 0, 1, 0});
      continue;
    }
    spans.push_back(span(std::min(px[i - 1], px[i]), std::max(px[i - 1], px[i]),
                         std::min(py[i - 1], py[i]), std::max(py[i - 1], py[i]), half + 1, clip));
  }
  Coverage coverage(bounds(spans));
  if (coverage.area().empty()) return;
  for (size_t i = 1; i < n; ++i) {
    const Span& s = spans[i - 1];
    for (int y = s.y0; y <= s.y1; ++y)
      for (int x = s.x0; x <= s.x1; ++x) {
        const double d = segment_distance(x + 0.5, y + 0.5, px[i - 1], py[i - 1], px[i], py[i]);
        const double c = std::clamp(half + 0.5 - d, 0.0, 1.0);
        if (c > 0) coverage.mark(x, y, c);
      }
  }
  coverage.blend_into(image, colour);
}

void draw_rings(Image& image, const std::vector<Ring>& rings, double width, Rgb colour,
                const PixelRect& clip_rect) {
  const PixelRect clip = inside(clip_rect, image);
  if (clip.empty()) return;
  const double half = 0.5 * width;
  std::vector<Span> spans;
  spans.reserve(rings.size());
  for (const Ring& ring : rings) {
    if (!finite(ring.cx, ring.cy) || !(ring.r > 0)) {
      spans.push_back({1, 0, 1, 0});
      continue;
    }
    const double reach = ring.r + half + 1;
    spans.push_back(span(ring.cx - reach, ring.cx + reach, ring.cy - reach, ring.cy + reach, 0, clip));
  }
  Coverage coverage(bounds(spans));
  if (coverage.area().empty()) return;
  for (size_t k = 0; k < rings.size(); ++k) {
    const Span& s = spans[k];
    const Ring& ring = rings[k];
    const double outer = ring.r + half + 1, inner = std::max(0.0, ring.r - half - 1);
    for (int y = s.y0; y <= s.y1; ++y) {
      const double dy = y + 0.5 - ring.cy;
      if (std::fabs(dy) > outer) continue;
      // Only the columns of the annulus: between the inner and the outer circle.
      const double out_x = std::sqrt(std::max(0.0, outer * outer - dy * dy));
      const double in_x = std::fabs(dy) < inner ? std::sqrt(inner * inner - dy * dy) : 0.0;
      for (int side : {-1, 1}) {
        const double a = ring.cx + side * in_x, b = ring.cx + side * out_x;
        const int x0 = std::max(s.x0, static_cast<int>(std::floor(std::min(a, b) - 0.5)));
        const int x1 = std::min(s.x1, static_cast<int>(std::ceil(std::max(a, b))));
        for (int x = x0; x <= x1; ++x) {
          const double d = std::fabs(std::hypot(x + 0.5 - ring.cx, dy) - ring.r);
          const double c = std::clamp(half + 0.5 - d, 0.0, 1.0);
          if (c > 0) coverage.mark(x, y, c);
        }
      }
    }
  }
  coverage.blend_into(image, colour);
}

void fill_triangles(Image& image, const std::vector<Triangle>& triangles, Rgb colour,
                    const PixelRect& clip_rect) {
  const PixelRect clip = inside(clip_rect, image);
  if (clip.empty()) return;
  std::vector<Span> spans;
  for (const Triangle& t : triangles) {
    bool ok = true;
    for (double v : t) ok = ok && std::isfinite(v);
    if (!ok) {
      spans.push_back({1, 0, 1, 0});
      continue;
    }
    spans.push_back(span(std::min({t[0], t[2], t[4]}), std::max({t[0], t[2], t[4]}),
                         std::min({t[1], t[3], t[5]}), std::max({t[1], t[3], t[5]}), 1, clip));
  }
  Coverage coverage(bounds(spans));
  if (coverage.area().empty()) return;
  for (size_t k = 0; k < triangles.size(); ++k) {
    const Triangle& t = triangles[k];
    const Span& s = spans[k];
    // Signed distances to the three edges, positive inside (whichever the winding).
    const double area2 = (t[2] - t[0]) * (t[5] - t[1]) - (t[3] - t[1]) * (t[4] - t[0]);
    if (area2 == 0) continue;
    const double sign = area2 > 0 ? 1.0 : -1.0;
    for (int y = s.y0; y <= s.y1; ++y)
      for (int x = s.x0; x <= s.x1; ++x) {
        const double qx = x + 0.5, qy = y + 0.5;
        double inside_by = std::numeric_limits<double>::infinity();
        for (int e = 0; e < 3; ++e) {
          const double ax = t[2 * e], ay = t[2 * e + 1];
          const double bx = t[(2 * e + 2) % 6], by = t[(2 * e + 3) % 6];
          const double length = std::hypot(bx - ax, by - ay);
          if (length == 0) continue;
          const double d = sign * ((bx - ax) * (qy - ay) - (by - ay) * (qx - ax)) / length;
          inside_by = std::min(inside_by, d);
        }
        const double c = std::clamp(inside_by + 0.5, 0.0, 1.0);
        if (c > 0) coverage.mark(x, y, c);
      }
  }
  coverage.blend_into(image, colour);
}

}  // namespace sphdrop::render
