#include "render/frame_spec.h"

#include "core/io/fields.h"
#include "render/colormap.h"

#include <cmath>
#include <stdexcept>

namespace sphdrop::render {

static void require(bool ok, const std::string& key, const std::string& why) {
  if (!ok) throw std::invalid_argument("output.frame." + key + ": " + why);
}

void validate(const FrameSpec& s) {
  const std::string range = "must be " + std::to_string(kMinFrameSide) + ".." +
                            std::to_string(kMaxFrameSide) + " pixels";
  require(s.width >= kMinFrameSide && s.width <= kMaxFrameSide, "width",
          std::to_string(s.width) + " " + range);
  require(s.height >= kMinFrameSide && s.height <= kMaxFrameSide, "height",
          std::to_string(s.height) + " " + range);
  try {
    Colormap::named(s.colormap);
  } catch (const std::invalid_argument& e) {
    require(false, "colormap", e.what());
  }
  require(!s.color_by.empty(), "color_by", "names no field");
  require(std::isfinite(s.radius) && s.radius > 0, "particle_radius", "must be positive");
  require(s.view.valid(), "view", "needs finite xmin < xmax and ymin < ymax");
  require(std::isfinite(s.limits[0]) && std::isfinite(s.limits[1]) && s.limits[0] < s.limits[1],
          "limits", "needs finite lo < hi");
  require(std::isfinite(s.camera.azimuth_deg) && std::fabs(s.camera.azimuth_deg) <= 360,
          "camera.azimuth", "must be -360..360 degrees");
  require(std::isfinite(s.camera.elevation_deg) && std::fabs(s.camera.elevation_deg) <= 90,
          "camera.elevation", "must be -90..90 degrees");
  require(s.camera.valid(), "camera.distance", "must be positive (0 in the options = fit the drop)");
  require(std::isfinite(s.slice_offset), "slice.offset", "must be finite");
  require(std::isfinite(s.slice_half_width) && s.slice_half_width > 0, "slice.half_width",
          "must be positive");
  require(s.font_px >= 0 && s.font_px <= 400, "font", "size must be 0..400 pixels");
}

View3d parse_view3d(const std::string& name, View3d fallback) {
  if (name == "auto") return fallback;
  if (name == "slice") return View3d::Slice;
  if (name == "lit") return View3d::Lit;
  if (name == "half_cut") return View3d::HalfCut;
  throw std::invalid_argument("output.frame.view3d: unknown view '" + name +
                              "' (choose auto, slice, lit or half_cut)");
}

const char* to_string(View3d view) {
  switch (view) {
    case View3d::Slice: return "slice";
    case View3d::Lit: return "lit";
    case View3d::HalfCut: return "half_cut";
  }
  return "slice";
}

static Overlays::Circles parse_circles(const std::string& name) {
  if (name == "off") return Overlays::Circles::Off;
  if (name == "sample") return Overlays::Circles::Sample;
  if (name == "all") return Overlays::Circles::All;
  throw std::invalid_argument("output.frame.overlay.smoothing_length: unknown choice '" + name +
                              "' (choose off, sample or all)");
}

FrameSpec frame_spec(const FrameOptions& o, const ViewBox& view, const std::array<double, 2>& limits,
                     const Camera& placement) {
  require(o.style == "paper" || o.style == "field", "style",
          "unknown style '" + o.style + "' (choose paper or field)");
  FrameSpec s;
  s.width = o.width;
  s.height = o.height;
  s.field = o.style == "field";
  s.color_by = o.color_by;
  s.colormap = o.colormap;
  s.radius = o.particle_radius;
  s.view = view;
  s.limits = limits;
  s.view3d = parse_view3d(o.view3d);
  s.camera = placement;
  s.camera.azimuth_deg = o.camera_azimuth;
  s.camera.elevation_deg = o.camera_elevation;
  if (o.camera_distance > 0) s.camera.distance = o.camera_distance;
  s.slice_offset = o.slice_offset;
  // 0 (options built by hand) = the lattice spacing, which the default disc radius is 0.4 of.
  s.slice_half_width = o.slice_half_width > 0 ? o.slice_half_width : 2.5 * o.particle_radius;
  s.overlays.smoothing = parse_circles(o.smoothing_circles);
  s.overlays.velocity = o.velocity_arrows;
  s.overlays.ellipse = o.inertia_ellipse;
  s.overlays.interface = o.interface_layer;
  validate(s);
  return s;
}

std::string field_label(const std::string& field) {
  if (const io::ParticleField* f = io::find_field(field)) return f->label;
  std::string label = field;
  for (char& c : label)
    if (c == '_') c = ' ';
  return label;
}

}  // namespace sphdrop::render
