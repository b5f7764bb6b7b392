#include "render/svg_canvas.h"

#include "render/colormap.h"
#include "render/png_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace sphdrop::render {
namespace {

/// A coordinate with at most two decimals and no trailing zeros.
std::string num(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", v);
  std::string s = buffer;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

std::string hex(Rgb c) {
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", c.r, c.g, c.b);
  return buffer;
}

std::string rect_attributes(const PixelRect& r) {
  return "x=\"" + std::to_string(r.x) + "\" y=\"" + std::to_string(r.y) + "\" width=\"" +
         std::to_string(r.w) + "\" height=\"" + std::to_string(r.h) + "\"";
}

}  // namespace

std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* const alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t a = bytes[i];
    const std::uint32_t b = i + 1 < bytes.size() ? bytes[i + 1] : 0;
    const std::uint32_t c = i + 2 < bytes.size() ? bytes[i + 2] : 0;
    const std::uint32_t triple = (a << 16) | (b << 8) | c;
    out += alphabet[(triple >> 18) & 63];
    out += alphabet[(triple >> 12) & 63];
    out += i + 1 < bytes.size() ? alphabet[(triple >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? alphabet[triple & 63] : '=';
  }
  return out;
}

SvgCanvas::SvgCanvas(Font& font, int width, int height, double dpi)
    : Canvas(font), width_(width), height_(height), dpi_(dpi) {
  if (width < 1 || height < 1) throw std::invalid_argument("svg: empty canvas");
}

std::string SvgCanvas::open_clip(const PixelRect& clip) {
  const std::string id = "clip" + std::to_string(next_id_++);
  body_ << "<clipPath id=\"" << id << "\"><rect " << rect_attributes(clip) << "/></clipPath>\n"
        << "<g clip-path=\"url(#" << id << ")\">\n";
  return "</g>\n";
}

void SvgCanvas::fill(const PixelRect& rect, Rgb colour) {
  if (rect.empty()) return;
  body_ << "<rect " << rect_attributes(rect) << " fill=\"" << hex(colour) << "\"/>\n";
}

void SvgCanvas::polyline(const std::vector<double>& px, const std::vector<double>& py,
                         double width, Rgb colour, const PixelRect& clip) {
  const size_t n = std::min(px.size(), py.size());
  std::vector<std::string> runs;
  std::string points;
  int count = 0;
  auto close_run = [&] {
    if (count >= 2) runs.push_back(points);
    points.clear();
    count = 0;
  };
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(px[i]) || !std::isfinite(py[i])) {
      close_run();
      continue;
    }
    points += (count ? " " : "") + num(px[i]) + "," + num(py[i]);
    ++count;
  }
  close_run();
  if (runs.empty()) return;
  const std::string end = open_clip(clip);
  body_ << "<g fill=\"none\" stroke=\"" << hex(colour) << "\" stroke-width=\"" << num(width)
        << "\" stroke-linejoin=\"round\" stroke-linecap=\"round\">\n";
  for (const auto& run : runs) body_ << "<polyline points=\"" << run << "\"/>\n";
  body_ << "</g>\n" << end;
}

void SvgCanvas::rings(const std::vector<Ring>& rings, double width, Rgb colour,
                      const PixelRect& clip) {
  if (rings.empty()) return;
  const std::string end = open_clip(clip);
  body_ << "<g fill=\"none\" stroke=\"" << hex(colour) << "\" stroke-width=\"" << num(width) << "\">\n";
  for (const Ring& r : rings)
    if (std::isfinite(r.cx) && std::isfinite(r.cy) && r.r > 0)
      body_ << "<circle cx=\"" << num(r.cx) << "\" cy=\"" << num(r.cy) << "\" r=\"" << num(r.r) << "\"/>\n";
  body_ << "</g>\n" << end;
}

void SvgCanvas::triangles(const std::vector<Triangle>& triangles, Rgb colour, const PixelRect& clip) {
  if (triangles.empty()) return;
  std::string d;
  for (const Triangle& t : triangles) {
    bool ok = true;
    for (double v : t) ok = ok && std::isfinite(v);
    if (!ok) continue;
    d += "M" + num(t[0]) + "," + num(t[1]) + "L" + num(t[2]) + "," + num(t[3]) + "L" + num(t[4]) +
         "," + num(t[5]) + "Z";
  }
  if (d.empty()) return;
  const std::string end = open_clip(clip);
  body_ << "<path d=\"" << d << "\" fill=\"" << hex(colour) << "\"/>\n" << end;
}

void SvgCanvas::gradient(const PixelRect& rect, const Colormap& map) {
  const std::string id = "gradient" + std::to_string(next_id_++);
  body_ << "<linearGradient id=\"" << id << "\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">\n";
  constexpr int stops = 32;
  for (int k = 0; k <= stops; ++k) {
    const double t = static_cast<double>(k) / stops;
    body_ << "<stop offset=\"" << num(t) << "\" stop-color=\"" << hex(map.at(t)) << "\"/>\n";
  }
  body_ << "</linearGradient>\n<rect " << rect_attributes(rect) << " fill=\"url(#" << id << ")\"/>\n";
}

void SvgCanvas::disc_layer(Renderer&, const DiscScene& scene) {
  fill({0, 0, scene.width, scene.height}, scene.background);
  const PlotMapping& m = scene.mapping;
  const double r = std::max(scene.radius * m.pixels_per_unit_x(), kMinDiscRadiusPx);
  const std::string end = open_clip(m.rect);
  const bool one_colour = scene.colours.size() == 1;
  if (one_colour) body_ << "<g fill=\"" << hex(scene.colours[0]) << "\">\n";
  const PixelRect& p = m.rect;
  for (size_t i = 0; i < scene.x.size(); ++i) {
    const double cx = m.px(scene.x[i]), cy = m.py(scene.y[i]);
    if (!std::isfinite(cx) || !std::isfinite(cy)) continue;
    if (cx + r < p.x || cx - r > p.right() || cy + r < p.y || cy - r > p.bottom()) continue;
    body_ << "<circle cx=\"" << num(cx) << "\" cy=\"" << num(cy) << "\" r=\"" << num(r) << "\"";
    if (!one_colour) body_ << " fill=\"" << hex(scene.colours[i]) << "\"";
    body_ << "/>\n";
  }
  if (one_colour) body_ << "</g>\n";
  body_ << end;
}

void SvgCanvas::sphere_layer(Renderer& renderer, const SphereScene& scene) {
  fill({0, 0, scene.width, scene.height}, scene.background);
  const Image view = renderer.draw(scene).crop(scene.viewport);
  body_ << "<image " << rect_attributes(scene.viewport)
        << " preserveAspectRatio=\"none\" xlink:href=\"data:image/png;base64,"
        << base64(encode_png(view, {})) << "\"/>\n";
}

void SvgCanvas::begin_group(int dx, int dy) {
  ++depth_;
  body_ << "<g transform=\"translate(" << dx << "," << dy << ")\">\n";
}

void SvgCanvas::end_group() {
  if (depth_ == 0) throw std::logic_error("svg: end_group without begin_group");
  --depth_;
  body_ << "</g>\n";
}

void SvgCanvas::draw_text(const std::string& utf8, int px, const TextMask& mask,
                          const PixelRect& box, Anchor anchor, Rgb colour, bool rotated) {
  // The anchor along the text's own direction picks text-anchor; across it, the baseline.
  const double along = rotated ? 1.0 - anchor.fy : anchor.fx;
  const char* text_anchor = along < 0.25 ? "start" : along > 0.75 ? "end" : "middle";
  const double x = rotated ? box.x + mask.baseline : box.x + anchor.fx * box.w;
  const double y = rotated ? box.y + anchor.fy * box.h : box.y + mask.baseline;
  body_ << "<text x=\"" << num(x) << "\" y=\"" << num(y) << "\" font-size=\"" << px
        << "\" text-anchor=\"" << text_anchor << "\" fill=\"" << hex(colour) << "\"";
  if (rotated) body_ << " transform=\"rotate(-90 " << num(x) << " " << num(y) << ")\"";
  body_ << ">" << xml_escape(utf8) << "</text>\n";
}

std::string SvgCanvas::document() const {
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" "
         "version=\"1.1\"";
  if (dpi_ > 0)
    out << " width=\"" << num(width_ / dpi_ * 25.4) << "mm\" height=\"" << num(height_ / dpi_ * 25.4)
        << "mm\"";
  else
    out << " width=\"" << width_ << "\" height=\"" << height_ << "\"";
  out << " viewBox=\"0 0 " << width_ << " " << height_ << "\" "
      << "font-family=\"DejaVu Sans, Verdana, sans-serif\">\n"
      << "<rect x=\"0\" y=\"0\" width=\"" << width_ << "\" height=\"" << height_
      << "\" fill=\"#ffffff\"/>\n"
      << body_.str() << "</svg>\n";
  return out.str();
}

}  // namespace sphdrop::render
