// SVG output of the figure layouts (sheets and plots): the Canvas drawn as SVG 1.1 elements,
// text as <text> in DejaVu Sans at the pixel sizes the raster uses, discs as <circle>,
// lines as <polyline>, the colour bar as a <linearGradient>, and a lit 3-D view (which only
// exists as a raster) as an embedded PNG <image>. One SVG user unit is one pixel of the PNG;
// the document's physical size comes from the resolution.
#pragma once

#include "render/canvas.h"

#include <sstream>
#include <string>

namespace sphdrop::render {

class SvgCanvas final : public Canvas {
 public:
  /// `dpi` > 0 gives the document a physical size (width = width_px / dpi inches, in mm);
  /// otherwise it is sized in pixels.
  SvgCanvas(Font& font, int width, int height, double dpi = 0.0);

  void fill(const PixelRect& rect, Rgb colour) override;
  void polyline(const std::vector<double>& px, const std::vector<double>& py, double width,
                Rgb colour, const PixelRect& clip) override;
  void rings(const std::vector<Ring>& rings, double width, Rgb colour, const PixelRect& clip) override;
  void triangles(const std::vector<Triangle>& triangles, Rgb colour, const PixelRect& clip) override;
  void gradient(const PixelRect& rect, const Colormap& map) override;
  void disc_layer(Renderer& renderer, const DiscScene& scene) override;
  void sphere_layer(Renderer& renderer, const SphereScene& scene) override;
  void begin_group(int dx, int dy) override;
  void end_group() override;

  /// The complete document.
  std::string document() const;

 protected:
  void draw_text(const std::string& utf8, int px, const TextMask& mask, const PixelRect& box,
                 Anchor anchor, Rgb colour, bool rotated) override;

 private:
  /// Opens <g clip-path=...> for `clip`; returns the closing tag to write afterwards.
  std::string open_clip(const PixelRect& clip);
  int width_, height_;
  double dpi_;
  int next_id_ = 0;
  int depth_ = 0;
  std::ostringstream body_;
};

/// Text made safe for XML character data and attribute values.
std::string xml_escape(const std::string& text);

/// RFC 4648 base64 of `bytes`.
std::string base64(const std::vector<std::uint8_t>& bytes);

}  // namespace sphdrop::render
