// Paints one frame: discs through a Renderer, then on the CPU the axes with ticks, numeric
// labels and names, the title band (time label by default) and, in the field style, a
// labelled colour bar.
#pragma once

#include "core/run/frame_data.h"
#include "render/font.h"
#include "render/frame_layout.h"
#include "render/frame_spec.h"
#include "render/renderer.h"

#include <string>
#include <vector>

namespace sphdrop::render {

struct FrameTitles {
  std::string left;   // empty: "t = <time>"
  std::string right;  // may be empty
};

/// Disc colours: black in the paper style; in the field style the colour map of `color_by`
/// between the spec's limits. Throws std::invalid_argument ("output.frame.color_by: ...") when
/// the frame lacks the field or its length differs from the particle count.
std::vector<Rgb> disc_colours(const FrameSpec& spec, const FrameData& frame);

/// The disc scene of a frame under a layout (exposed for tests and benchmarks).
DiscScene disc_scene(const FrameSpec& spec, const FrameLayout& layout, const FrameData& frame);

/// "t = 62.0"
std::string time_label(double time);

Image paint_frame(Renderer& renderer, Font& font, const FrameSpec& spec, const FrameData& frame,
                  const FrameTitles& titles = {});

/// The colour bar alone (gradient, frame, ticks, labels, rotated name) into `bar`.
void draw_colour_bar(Image& image, Font& font, const PixelRect& bar, const FrameSpec& spec,
                     int font_px);

}  // namespace sphdrop::render
