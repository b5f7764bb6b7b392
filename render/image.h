// An 8-bit RGB raster with a top-left origin (rows top to bottom), the common currency of the
// render module: the GPU renderer returns one, text, axes and plots draw onto one, PNG stores it.
#pragma once

#include "core/uninitialised_allocator.h"

#include <cstdint>
#include <vector>

namespace sphdrop::render {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(Rgb a, Rgb b) { return a.r == b.r && a.g == b.g && a.b == b.b; }
  friend bool operator!=(Rgb a, Rgb b) { return !(a == b); }
};

/// A frame-sized buffer that is overwritten at once need not be zeroed first.
using ByteBuffer = UninitialisedVector<std::uint8_t>;

inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};

/// A rectangle of pixels: columns [x, x + w), rows [y, y + h).
struct PixelRect {
  int x = 0, y = 0, w = 0, h = 0;
  int right() const { return x + w; }
  int bottom() const { return y + h; }
  bool empty() const { return w <= 0 || h <= 0; }
  bool contains(int px, int py) const { return px >= x && px < x + w && py >= y && py < y + h; }
};

class Image {
 public:
  Image() = default;
  /// Throws std::invalid_argument for a negative size.
  Image(int width, int height, Rgb fill = kWhite);
  /// Same, the pixels left for the caller to overwrite.
  struct Uninitialised {};
  Image(int width, int height, Uninitialised);

  int width() const { return width_; }
  int height() const { return height_; }
  Rgb at(int x, int y) const;
  void set(int x, int y, Rgb colour);
  /// Mixes `colour` into the pixel with weight `alpha` in [0, 1]; ignores pixels outside.
  void blend(int x, int y, Rgb colour, float alpha);
  /// Fills the part of `rect` inside the image.
  void fill(const PixelRect& rect, Rgb colour);
  /// Copies `source` with its top-left corner at (x, y), clipped to this image.
  void paste(const Image& source, int x, int y);
  /// The part of the image inside `rect` (clipped to the image).
  Image crop(const PixelRect& rect) const;
  /// Whether every pixel has r = g = b (the image can be stored as grey levels).
  bool grey() const;
  /// The grey levels (one byte per pixel) when the image is grey; false (and `levels` left
  /// partly written) as soon as a pixel is not.
  bool grey_levels(ByteBuffer& levels) const;

  /// Row-major RGB bytes, 3 per pixel, top row first.
  const ByteBuffer& bytes() const { return bytes_; }
  ByteBuffer& bytes() { return bytes_; }

 private:
  int width_ = 0, height_ = 0;
  ByteBuffer bytes_;
};

}  // namespace sphdrop::render
