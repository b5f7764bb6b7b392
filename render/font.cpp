#include "render/font.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <stdexcept>

#ifndef SPHDROP_FONT_PATH
#define SPHDROP_FONT_PATH "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#endif

namespace sphdrop::render {

std::filesystem::path default_font_path() { return SPHDROP_FONT_PATH; }

namespace {

struct Glyph {
  int left = 0, top = 0, width = 0, rows = 0, advance = 0;  // pixels
  std::vector<std::uint8_t> coverage;
};

struct SizeMetrics {
  int ascender = 0, descender = 0;  // both positive, pixels
};

}  // namespace

struct Font::Face {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  int current_size = 0;
  std::map<std::pair<int, char32_t>, Glyph> glyphs;
  std::map<int, SizeMetrics> metrics;

  ~Face() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }

  void select_size(int pixel_size) {
    if (pixel_size == current_size) return;
    if (FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(pixel_size)) != 0)
      throw std::runtime_error("font: cannot select size " + std::to_string(pixel_size) + " px");
    current_size = pixel_size;
  }

  const SizeMetrics& size_metrics(int pixel_size) {
    auto it = metrics.find(pixel_size);
    if (it != metrics.end()) return it->second;
    select_size(pixel_size);
    SizeMetrics m;
    m.ascender = static_cast<int>((face->size->metrics.ascender + 63) >> 6);
    m.descender = static_cast<int>((-face->size->metrics.descender + 63) >> 6);
    return metrics.emplace(pixel_size, m).first->second;
  }

  const Glyph& glyph(char32_t code, int pixel_size) {
    const auto key = std::make_pair(pixel_size, code);
    auto it = glyphs.find(key);
    if (it != glyphs.end()) return it->second;
    select_size(pixel_size);
    Glyph g;
    if (FT_Load_Char(face, code, FT_LOAD_RENDER | FT_LOAD_TARGET_NORMAL) == 0) {
      const FT_GlyphSlot slot = face->glyph;
      const FT_Bitmap& bm = slot->bitmap;
      g.left = slot->bitmap_left;
      g.top = slot->bitmap_top;
      g.width = static_cast<int>(bm.width);
      g.rows = static_cast<int>(bm.rows);
      g.advance = static_cast<int>((slot->advance.x + 32) >> 6);
      g.coverage.resize(static_cast<size_t>(g.width) * g.rows);
      for (int r = 0; r < g.rows; ++r)
        std::copy_n(bm.buffer + static_cast<ptrdiff_t>(r) * bm.pitch, g.width,
                    g.coverage.begin() + static_cast<ptrdiff_t>(r) * g.width);
    }
    return glyphs.emplace(key, std::move(g)).first->second;
  }
};

Font::Font(const std::filesystem::path& file) : face_(std::make_unique<Face>()) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw std::runtime_error("font file " + file.string() +
                             " not found (Debian: apt-get install fonts-dejavu-core)");
  if (FT_Init_FreeType(&face_->library) != 0)
    throw std::runtime_error("FreeType initialisation failed");
  if (FT_New_Face(face_->library, file.c_str(), 0, &face_->face) != 0)
    throw std::runtime_error("font file " + file.string() + " is not a font FreeType can read");
}

Font::~Font() = default;
Font::Font(Font&&) noexcept = default;
Font& Font::operator=(Font&&) noexcept = default;

std::vector<char32_t> decode_utf8(const std::string& text) {
  std::vector<char32_t> out;
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = s[i];
    int extra = -1;
    char32_t code = 0;
    if (c < 0x80) extra = 0, code = c;
    else if ((c >> 5) == 0x6) extra = 1, code = c & 0x1F;
    else if ((c >> 4) == 0xE) extra = 2, code = c & 0x0F;
    else if ((c >> 3) == 0x1E) extra = 3, code = c & 0x07;
    bool ok = extra >= 0 && i + static_cast<size_t>(extra) < n;
    for (int k = 1; ok && k <= extra; ++k) {
      if ((s[i + k] & 0xC0) != 0x80) ok = false;
      else code = (code << 6) | (s[i + k] & 0x3F);
    }
    if (!ok) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    out.push_back(code);
    i += static_cast<size_t>(extra) + 1;
  }
  return out;
}

TextMask Font::render(const std::string& utf8, int pixel_size) {
  if (pixel_size < 1 || pixel_size > 1000)
    throw std::invalid_argument("font size " + std::to_string(pixel_size) + " px out of range");
  const auto codes = decode_utf8(utf8);
  const SizeMetrics m = face_->size_metrics(pixel_size);
  // First pass: the horizontal extent, including ink that overhangs the advance box.
  int pen = 0, min_x = 0, max_x = 0;
  for (char32_t code : codes) {
    const Glyph& g = face_->glyph(code, pixel_size);
    min_x = std::min(min_x, pen + g.left);
    max_x = std::max(max_x, pen + g.left + g.width);
    pen += g.advance;
  }
  max_x = std::max(max_x, pen);
  TextMask mask;
  mask.width = max_x - min_x;
  mask.height = m.ascender + m.descender;
  mask.baseline = m.ascender;
  mask.coverage.assign(static_cast<size_t>(mask.width) * mask.height, 0);
  pen = -min_x;
  for (char32_t code : codes) {
    const Glyph& g = face_->glyph(code, pixel_size);
    for (int r = 0; r < g.rows; ++r) {
      const int y = mask.baseline - g.top + r;
      if (y < 0 || y >= mask.height) continue;
      for (int c = 0; c < g.width; ++c) {
        const int x = pen + g.left + c;
        auto& cell = mask.coverage[static_cast<size_t>(y) * mask.width + x];
        cell = std::max(cell, g.coverage[static_cast<size_t>(r) * g.width + c]);
      }
    }
    pen += g.advance;
  }
  return mask;
}

int Font::width(const std::string& utf8, int pixel_size) { return render(utf8, pixel_size).width; }

PixelRect Font::draw(Image& image, const std::string& utf8, int pixel_size, int x, int y,
                     Anchor anchor, Rgb colour) {
  return draw_mask(image, render(utf8, pixel_size), x, y, anchor, colour);
}

TextMask rotated_ccw(const TextMask& mask) {
  TextMask out;
  out.width = mask.height;
  out.height = mask.width;
  out.baseline = mask.baseline;  // now a column: the baseline is at x = baseline
  out.coverage.resize(mask.coverage.size());
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x)
      out.coverage[static_cast<size_t>(mask.width - 1 - x) * out.width + y] = mask.at(x, y);
  return out;
}

PixelRect draw_mask(Image& image, const TextMask& mask, int x, int y, Anchor anchor, Rgb colour) {
  const int x0 = x - static_cast<int>(std::lround(anchor.fx * mask.width));
  const int y0 = y - static_cast<int>(std::lround(anchor.fy * mask.height));
  for (int r = 0; r < mask.height; ++r)
    for (int c = 0; c < mask.width; ++c) {
      const std::uint8_t a = mask.at(c, r);
      if (a) image.blend(x0 + c, y0 + r, colour, a / 255.0f);
    }
  return {x0, y0, mask.width, mask.height};
}

}  // namespace sphdrop::render
