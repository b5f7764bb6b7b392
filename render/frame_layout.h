// Where things go on a frame: the plot rectangle (the view box, equal aspect), the title band
// above it, and in the `field` style the colour bar to its right. Sizes scale with the canvas.
#pragma once

#include "render/image.h"
#include "render/view_box.h"

namespace sphdrop::render {

struct FrameLayout {
  /// False when the canvas is too small for axes and text: the plot then fills the canvas.
  bool decorated = true;
  int font_px = 20;
  PixelRect plot;        // the view box maps exactly onto it
  PixelRect title;       // band above the plot for the time label and captions
  PixelRect colour_bar;  // empty unless requested
};

/// Font size for a canvas: about 1/40 of its smaller side, at least 9 px.
int frame_font_px(int width, int height);

/// `font_px` > 0 fixes the font size (figures sized in physical units); 0 picks frame_font_px.
FrameLayout layout_frame(int width, int height, const ViewBox& view, bool colour_bar, int font_px = 0);

}  // namespace sphdrop::render
