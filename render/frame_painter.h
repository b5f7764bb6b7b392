// Paints one frame on a Canvas: the particle layer through a Renderer (discs for 2-D frames
// and slices, lit spheres for the 3-D views), the overlays, then the axes with ticks on all
// four sides, numeric labels and names (a frame and an orientation triad for lit views), the
// title band (panel letter, time, kernel caption), notes in the plot's corners and, in the
// field style, a labelled colour bar.
#pragma once

#include "core/run/frame_data.h"
#include "render/canvas.h"
#include "render/frame_layout.h"
#include "render/frame_spec.h"
#include "render/renderer.h"

#include <string>
#include <vector>

namespace sphdrop::render {

struct FrameTitles {
  std::string left;    // empty: "t = <time>"
  std::string right;   // e.g. the kernel caption; may be empty
  std::string letter;  // panel letter on sheets ("a" is drawn "(a)"); may be empty
};

/// Disc (and sphere) colours: black discs (light grey spheres) in the paper style, the
/// interface layer in its colour when that overlay is on; in the field style the colour map of
/// `color_by` between the spec's limits. Throws std::invalid_argument
/// ("output.frame.color_by: ...") when the frame lacks the field or its length differs from
/// the particle count.
std::vector<Rgb> disc_colours(const FrameSpec& spec, const FrameData& frame);

/// The disc scene of a 2-D frame (or of a slice's particles) under a layout.
DiscScene disc_scene(const FrameSpec& spec, const FrameLayout& layout, const FrameData& frame);

/// The sphere scene of a 3-D frame's particles under a layout (the view fills the plot; the
/// half-cut view cuts at the centre of mass).
SphereScene sphere_scene(const FrameSpec& spec, const FrameLayout& layout, const FrameData& frame);

/// The particles a 3-D view draws: the slab of a slice, all of them for the lit and half-cut
/// views (the renderer cuts the latter at the plane through the centre of mass facing the
/// camera); the frame itself for a 2-D frame.
FrameData drawn_particles(const FrameSpec& spec, const FrameData& frame);

/// "t = 62.0"
std::string time_label(double time);

void paint_frame(Canvas& canvas, Renderer& renderer, const FrameSpec& spec,
                 const FrameData& frame, const FrameTitles& titles = {});

/// The same into a new image.
Image paint_frame(Renderer& renderer, Font& font, const FrameSpec& spec, const FrameData& frame,
                  const FrameTitles& titles = {});

/// The colour bar alone (gradient, frame, ticks, labels, rotated name) into `bar`.
void draw_colour_bar(Canvas& canvas, const PixelRect& bar, const FrameSpec& spec, int font_px);

}  // namespace sphdrop::render
