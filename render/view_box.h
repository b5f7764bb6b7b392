// The data-space rectangle a frame shows, and its mapping onto a pixel rectangle.
#pragma once

#include "core/run/frame_data.h"
#include "render/image.h"

#include <array>

namespace sphdrop::render {

struct ViewBox {
  double xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  double width() const { return xmax - xmin; }
  double height() const { return ymax - ymin; }
  bool valid() const;  // finite, xmin < xmax, ymin < ymax
  std::array<double, 4> as_array() const { return {xmin, xmax, ymin, ymax}; }
  static ViewBox from_array(const std::array<double, 4>& a) { return {a[0], a[1], a[2], a[3]}; }
};

/// A square box centred on the particles' bounding box, whose half side is the larger
/// half-extent grown by `margin` (relative) plus the disc radius; for a 3-D frame at least the
/// radius of the ball about the box's centre that holds every particle (plus the disc radius).
/// Square, so a drop that oscillates between prolate and oblate stays inside. Throws
/// std::invalid_argument when the frame has no finite position.
ViewBox view_around(const FrameData& frame, double disc_radius, double margin = 0.25);

/// The smallest box holding both.
ViewBox union_of(const ViewBox& a, const ViewBox& b);

/// The box made square about its centre (the larger side kept).
ViewBox squared(const ViewBox& box);

/// Data -> pixel mapping of a view box onto a pixel rectangle; continuous pixel coordinates,
/// pixel (i, j) covering [i, i+1) x [j, j+1), y growing downwards.
struct PlotMapping {
  ViewBox view;
  PixelRect rect;
  double px(double x) const { return rect.x + (x - view.xmin) / view.width() * rect.w; }
  double py(double y) const { return rect.y + (view.ymax - y) / view.height() * rect.h; }
  double pixels_per_unit_x() const { return rect.w / view.width(); }
};

/// The largest rectangle inside `area` with the aspect ratio of `view`, centred in it.
PixelRect fit_equal_aspect(const PixelRect& area, const ViewBox& view);

}  // namespace sphdrop::render
