// Where figures are drawn. Frames, plots and sheets are laid out once against this interface
// and drawn either into an Image (RasterCanvas, for PNG) or as SVG elements with vector text
// (SvgCanvas), so that the PNG and the SVG of a figure come from the same layout code. All
// coordinates are continuous pixels (y down) relative to the current group's origin; text
// boxes are measured with the same FreeType font on both, so the layouts agree to the pixel.
#pragma once

#include "render/font.h"
#include "render/image.h"
#include "render/raster.h"
#include "render/renderer.h"

#include <string>
#include <vector>

namespace sphdrop::render {

class Colormap;

class Canvas {
 public:
  explicit Canvas(Font& font) : font_(font) {}
  virtual ~Canvas() = default;
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  Font& font() { return font_; }

  /// Draws UTF-8 text with the anchor point at (x, y), horizontal or reading bottom to top
  /// (`rotated`); returns its box. The text is also recorded (texts()).
  PixelRect text(const std::string& utf8, int px, int x, int y, Anchor anchor, Rgb colour,
                 bool rotated = false);
  /// The box text() would cover, without drawing.
  PixelRect text_box(const std::string& utf8, int px, int x, int y, Anchor anchor,
                     bool rotated = false);
  /// Every string drawn so far, in order.
  const std::vector<std::string>& texts() const { return texts_; }

  virtual void fill(const PixelRect& rect, Rgb colour) = 0;
  /// A line of `width` px through the points (non-finite points break it), clipped to `clip`.
  virtual void polyline(const std::vector<double>& px, const std::vector<double>& py,
                        double width, Rgb colour, const PixelRect& clip) = 0;
  /// Circle outlines of `width` px.
  virtual void rings(const std::vector<Ring>& rings, double width, Rgb colour,
                     const PixelRect& clip) = 0;
  virtual void triangles(const std::vector<Triangle>& triangles, Rgb colour,
                         const PixelRect& clip) = 0;
  /// A vertical colour-map gradient, the high end at the top.
  virtual void gradient(const PixelRect& rect, const Colormap& map) = 0;
  /// The particle layer of a frame: the whole scene canvas (background and particles) with its
  /// top-left corner at the group origin. Must come before anything else drawn over it.
  virtual void disc_layer(Renderer& renderer, const DiscScene& scene) = 0;
  virtual void sphere_layer(Renderer& renderer, const SphereScene& scene) = 0;

  /// Moves the origin by (dx, dy) until the matching end_group().
  virtual void begin_group(int dx, int dy) = 0;
  virtual void end_group() = 0;

 protected:
  /// Draws text whose mask has already been rendered; `box` is where the mask goes.
  virtual void draw_text(const std::string& utf8, int px, const TextMask& mask,
                         const PixelRect& box, Anchor anchor, Rgb colour, bool rotated) = 0;

 private:
  PixelRect place(const TextMask& mask, int x, int y, Anchor anchor) const;
  Font& font_;
  std::vector<std::string> texts_;
};

/// Draws into an Image.
class RasterCanvas final : public Canvas {
 public:
  RasterCanvas(Image& image, Font& font) : Canvas(font), image_(image) {}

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

 protected:
  void draw_text(const std::string& utf8, int px, const TextMask& mask, const PixelRect& box,
                 Anchor anchor, Rgb colour, bool rotated) override;

 private:
  PixelRect shifted(const PixelRect& r) const { return {r.x + ox_, r.y + oy_, r.w, r.h}; }
  std::vector<double> shifted(const std::vector<double>& v, int by) const;
  Image& image_;
  int ox_ = 0, oy_ = 0;
  std::vector<std::pair<int, int>> groups_;
};

}  // namespace sphdrop::render
