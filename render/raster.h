// Anti-aliased 2-D primitives on an Image, in continuous pixel coordinates (pixel (i, j) covers
// [i, i+1) x [j, j+1), y down): polylines, circle outlines and filled triangles. Each call
// accumulates the coverage of all its shapes per pixel (the maximum, so shapes of one call do
// not darken where they overlap) and blends the colour once.
#pragma once

#include "render/image.h"

#include <array>
#include <vector>

namespace sphdrop::render {

/// A polyline of `width` pixels through (px[i], py[i]), clipped to `clip`; non-finite points
/// break it.
void draw_polyline(Image& image, const std::vector<double>& px, const std::vector<double>& py,
                   double width, Rgb colour, const PixelRect& clip);

struct Ring {
  double cx = 0, cy = 0, r = 0;  // centre and radius in pixels
};

/// Circle outlines of `width` pixels centred on the radius, clipped to `clip`.
void draw_rings(Image& image, const std::vector<Ring>& rings, double width, Rgb colour,
                const PixelRect& clip);

using Triangle = std::array<double, 6>;  // x0, y0, x1, y1, x2, y2 in pixels

/// Filled triangles (either winding), clipped to `clip`.
void fill_triangles(Image& image, const std::vector<Triangle>& triangles, Rgb colour,
                    const PixelRect& clip);

}  // namespace sphdrop::render
