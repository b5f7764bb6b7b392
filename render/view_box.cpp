#include "render/view_box.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sphdrop::render {

bool ViewBox::valid() const {
  return std::isfinite(xmin) && std::isfinite(xmax) && std::isfinite(ymin) &&
         std::isfinite(ymax) && xmin < xmax && ymin < ymax;
}

ViewBox view_around(const FrameData& frame, double disc_radius, double margin) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (size_t i = 0; i < frame.x.size() && i < frame.y.size(); ++i) {
    if (!std::isfinite(frame.x[i]) || !std::isfinite(frame.y[i])) continue;
    x0 = std::min(x0, frame.x[i]);
    x1 = std::max(x1, frame.x[i]);
    y0 = std::min(y0, frame.y[i]);
    y1 = std::max(y1, frame.y[i]);
  }
  if (!(x0 <= x1)) throw std::invalid_argument("cannot fit a view: the frame has no finite particle");
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  double half = 0.5 * std::max(x1 - x0, y1 - y0) * (1.0 + margin);
  // A 3-D drop may turn or round off (a cube relaxing to a ball): its slices stay inside the
  // ball about the box's centre that holds every particle.
  if (frame.z.size() == frame.x.size() && !frame.z.empty()) {
    double z0 = std::numeric_limits<double>::infinity(), z1 = -z0;
    for (double z : frame.z)
      if (std::isfinite(z)) z0 = std::min(z0, z), z1 = std::max(z1, z);
    const double cz = 0.5 * (z0 + z1);
    for (size_t i = 0; i < frame.x.size() && i < frame.y.size(); ++i) {
      const double r = std::sqrt((frame.x[i] - cx) * (frame.x[i] - cx) + (frame.y[i] - cy) * (frame.y[i] - cy) +
                                 (frame.z[i] - cz) * (frame.z[i] - cz));
      if (std::isfinite(r)) half = std::max(half, r);
    }
  }
  half += std::max(disc_radius, 0.0);
  if (!(half > 0)) half = 1.0;
  return {cx - half, cx + half, cy - half, cy + half};
}

ViewBox union_of(const ViewBox& a, const ViewBox& b) {
  return {std::min(a.xmin, b.xmin), std::max(a.xmax, b.xmax), std::min(a.ymin, b.ymin),
          std::max(a.ymax, b.ymax)};
}

ViewBox squared(const ViewBox& box) {
  const double half = 0.5 * std::max(box.width(), box.height());
  const double cx = 0.5 * (box.xmin + box.xmax), cy = 0.5 * (box.ymin + box.ymax);
  return {cx - half, cx + half, cy - half, cy + half};
}

PixelRect fit_equal_aspect(const PixelRect& area, const ViewBox& view) {
  const double scale = std::min(area.w / view.width(), area.h / view.height());
  const int w = std::max(1, static_cast<int>(std::floor(view.width() * scale + 1e-6)));
  const int h = std::max(1, static_cast<int>(std::floor(view.height() * scale + 1e-6)));
  return {area.x + (area.w - w) / 2, area.y + (area.h - h) / 2, w, h};
}

}  // namespace sphdrop::render
