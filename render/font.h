// Text through FreeType: a TrueType face rendered to anti-aliased coverage masks, drawn onto
// images with an anchor. Each Font owns its own FT_Library, so fonts in different threads are
// independent (FreeType's rule: one library per thread, or a lock).
#pragma once

#include "render/image.h"

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace sphdrop::render {

/// The font the module uses unless told otherwise (DejaVu Sans from fonts-dejavu-core; the path
/// is fixed at configure time by the CMake cache variable SPHDROP_FONT).
std::filesystem::path default_font_path();

/// A rendered line of text: 8-bit coverage, `height` = the font's ascender + descender, so
/// masks of different strings at one size line up; `baseline` is the row of the baseline.
struct TextMask {
  int width = 0, height = 0, baseline = 0;
  std::vector<std::uint8_t> coverage;  // row-major, width * height
  std::uint8_t at(int x, int y) const { return coverage[static_cast<size_t>(y) * width + x]; }
};

/// The mask turned 90 degrees counter-clockwise (text reading bottom to top).
TextMask rotated_ccw(const TextMask& mask);

/// Where (x, y) sits on the text box: fractions of its width and height (0, 0 = top-left,
/// 0.5, 0.5 = centre, 1, 1 = bottom-right).
struct Anchor {
  double fx = 0.0, fy = 0.0;
};

/// Blends `mask` in `colour` with the anchor point at (x, y); returns the box it covered.
PixelRect draw_mask(Image& image, const TextMask& mask, int x, int y, Anchor anchor, Rgb colour);

class Font {
 public:
  /// Throws std::runtime_error naming the file (and the Debian package) when it cannot be loaded.
  explicit Font(const std::filesystem::path& file = default_font_path());
  ~Font();
  Font(Font&&) noexcept;
  Font& operator=(Font&&) noexcept;
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  /// Renders UTF-8 text at `pixel_size` (em height in pixels). Unknown code points render as
  /// the font's missing-glyph box; invalid UTF-8 bytes are replaced by U+FFFD.
  TextMask render(const std::string& utf8, int pixel_size);
  /// Width in pixels of the rendered text.
  int width(const std::string& utf8, int pixel_size);

  /// Shortcut: render and draw.
  PixelRect draw(Image& image, const std::string& utf8, int pixel_size, int x, int y, Anchor anchor,
                 Rgb colour);

 private:
  struct Face;
  std::unique_ptr<Face> face_;
};

/// Decodes UTF-8 into code points (invalid sequences become U+FFFD).
std::vector<char32_t> decode_utf8(const std::string& text);

}  // namespace sphdrop::render
