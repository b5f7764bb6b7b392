#include "render/frame_layout.h"

#include <algorithm>
#include <cmath>

namespace sphdrop::render {

int frame_font_px(int width, int height) {
  return std::clamp(static_cast<int>(std::lround(std::min(width, height) / 40.0)), 9, 96);
}

FrameLayout layout_frame(int width, int height, const ViewBox& view, bool colour_bar, int font_px) {
  FrameLayout layout;
  const int fs = font_px > 0 ? font_px : frame_font_px(width, height);
  layout.font_px = fs;
  // Margins in font sizes: tick labels and the rotated axis name on the left, tick labels and
  // the axis name below, the title band above; the colour bar, its labels and name on the right.
  const int left = static_cast<int>(5.2 * fs), bottom = static_cast<int>(3.4 * fs);
  const int top = static_cast<int>(2.2 * fs);
  const int right = colour_bar ? static_cast<int>(8.0 * fs) : fs;
  const PixelRect area{left, top, width - left - right, height - top - bottom};
  if (area.w < std::max(3 * fs, width / 3) || area.h < std::max(3 * fs, height / 3)) {
    layout.decorated = false;
    layout.plot = fit_equal_aspect({0, 0, width, height}, view);
    return layout;
  }
  layout.plot = fit_equal_aspect(area, view);
  const PixelRect& p = layout.plot;
  layout.title = {p.x, std::max(0, p.y - static_cast<int>(1.9 * fs)), p.w,
                  static_cast<int>(1.6 * fs)};
  if (colour_bar)
    layout.colour_bar = {p.right() + static_cast<int>(1.2 * fs), p.y,
                         static_cast<int>(1.1 * fs), p.h};
  return layout;
}

}  // namespace sphdrop::render
