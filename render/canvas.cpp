#include "render/canvas.h"

#include "render/colormap.h"

#include <cmath>
#include <stdexcept>
#include <tuple>

namespace sphdrop::render {

PixelRect Canvas::place(const TextMask& mask, int x, int y, Anchor anchor) const {
  const int x0 = x - static_cast<int>(std::lround(anchor.fx * mask.width));
  const int y0 = y - static_cast<int>(std::lround(anchor.fy * mask.height));
  return {x0, y0, mask.width, mask.height};
}

PixelRect Canvas::text_box(const std::string& utf8, int px, int x, int y, Anchor anchor, bool rotated) {
  TextMask mask = font_.render(utf8, px);
  if (rotated) std::swap(mask.width, mask.height);
  return place(mask, x, y, anchor);
}

PixelRect Canvas::text(const std::string& utf8, int px, int x, int y, Anchor anchor, Rgb colour,
                       bool rotated) {
  const TextMask mask = rotated ? rotated_ccw(font_.render(utf8, px)) : font_.render(utf8, px);
  const PixelRect box = place(mask, x, y, anchor);
  texts_.push_back(utf8);
  draw_text(utf8, px, mask, box, anchor, colour, rotated);
  return box;
}

std::vector<double> RasterCanvas::shifted(const std::vector<double>& v, int by) const {
  std::vector<double> out(v);
  for (double& value : out) value += by;
  return out;
}

void RasterCanvas::fill(const PixelRect& rect, Rgb colour) { image_.fill(shifted(rect), colour); }

void RasterCanvas::polyline(const std::vector<double>& px, const std::vector<double>& py,
                            double width, Rgb colour, const PixelRect& clip) {
  draw_polyline(image_, shifted(px, ox_), shifted(py, oy_), width, colour, shifted(clip));
}

void RasterCanvas::rings(const std::vector<Ring>& rings, double width, Rgb colour,
                         const PixelRect& clip) {
  std::vector<Ring> moved(rings);
  for (Ring& r : moved) r.cx += ox_, r.cy += oy_;
  draw_rings(image_, moved, width, colour, shifted(clip));
}

void RasterCanvas::triangles(const std::vector<Triangle>& triangles, Rgb colour,
                             const PixelRect& clip) {
  std::vector<Triangle> moved(triangles);
  for (Triangle& t : moved)
    for (int k = 0; k < 6; ++k) t[k] += k % 2 ? oy_ : ox_;
  fill_triangles(image_, moved, colour, shifted(clip));
}

void RasterCanvas::gradient(const PixelRect& rect, const Colormap& map) {
  for (int row = 0; row < rect.h; ++row) {
    const double t = 1.0 - (row + 0.5) / rect.h;  // top = high end
    fill({rect.x, rect.y + row, rect.w, 1}, map.at(t));
  }
}

void RasterCanvas::disc_layer(Renderer& renderer, const DiscScene& scene) {
  image_.paste(renderer.draw(scene), ox_, oy_);
}

void RasterCanvas::sphere_layer(Renderer& renderer, const SphereScene& scene) {
  image_.paste(renderer.draw(scene), ox_, oy_);
}

void RasterCanvas::begin_group(int dx, int dy) {
  groups_.emplace_back(ox_, oy_);
  ox_ += dx;
  oy_ += dy;
}

void RasterCanvas::end_group() {
  if (groups_.empty()) throw std::logic_error("canvas: end_group without begin_group");
  std::tie(ox_, oy_) = groups_.back();
  groups_.pop_back();
}

void RasterCanvas::draw_text(const std::string&, int, const TextMask& mask, const PixelRect& box,
                             Anchor, Rgb colour, bool) {
  draw_mask(image_, mask, box.x + ox_, box.y + oy_, {0.0, 0.0}, colour);
}

}  // namespace sphdrop::render
