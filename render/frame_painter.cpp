#include "render/frame_painter.h"

#include "render/axes.h"
#include "render/colormap.h"
#include "render/overlays.h"
#include "render/ticks.h"
#include "render/view3d.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace sphdrop::render {
namespace {

/// Spheres in the paper style: a light grey that the head light shades; their cut faces darker.
constexpr Rgb kSphereGrey{190, 192, 198};
constexpr double kCutFaceShade = 0.5;
/// Spheres are drawn 1.25 times the disc radius: with the default disc radius of 0.4 spacing
/// that is half the spacing, spheres that touch, so the surface reads as closed.
constexpr double kSphereScale = 1.25;

std::string degrees(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g\u00B0", value);
  return typographic_minus(buffer);
}

std::string short_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", value);
  return typographic_minus(buffer);
}

/// The note a 3-D view puts in the plot's top-left corner.
std::string view_note(const FrameSpec& spec, const FrameData& frame) {
  switch (spec.view3d) {
    case View3d::Slice:
      return "slice |z \u2212 z\u2080| < " + short_number(spec.slice_half_width) + ", z\u2080 = " +
             format_tick(centre_of_mass(frame).z + spec.slice_offset, 0.01);
    case View3d::Lit:
      return "azimuth " + degrees(spec.camera.azimuth_deg) + ", elevation " +
             degrees(spec.camera.elevation_deg);
    case View3d::HalfCut:
      return "half cut (front half removed), azimuth " + degrees(spec.camera.azimuth_deg) +
             ", elevation " + degrees(spec.camera.elevation_deg);
  }
  return "";
}

AxesStyle axes_style(int fs) {
  AxesStyle axes;
  axes.font_px = fs;
  axes.tick_px = std::max(3, fs / 3);
  axes.line_px = std::max(1, fs / 16);
  return axes;
}

void draw_titles(Canvas& canvas, const FrameLayout& layout, const FrameTitles& titles, double time) {
  const PixelRect& band = layout.title;
  const int fs = layout.font_px;
  int x = band.x;
  if (!titles.letter.empty())
    x = canvas.text("(" + titles.letter + ")", fs, x, band.bottom(), {0.0, 1.0}, kBlack).right() + fs / 2;
  const std::string left = titles.left.empty() ? time_label(time) : titles.left;
  const int left_end = canvas.text(left, fs, x, band.bottom(), {0.0, 1.0}, kBlack).right();
  if (titles.right.empty()) return;
  // The caption shrinks to the room left of the band (small panels), down to 7 px.
  const int room = band.right() - left_end - fs / 2;
  for (int size = fs; size >= 7; --size)
    if (canvas.text_box(titles.right, size, 0, 0, {}).w <= room) {
      canvas.text(titles.right, size, band.right(), band.bottom(), {1.0, 1.0}, kBlack);
      return;
    }
}

/// x, y and z as short arrows from a corner of the plot, projected by the camera.
void draw_orientation_triad(Canvas& canvas, const Camera& camera, const PixelRect& plot, int fs) {
  const double ox = plot.x + 2.2 * fs, oy = plot.bottom() - 2.2 * fs, length = 1.6 * fs;
  const Vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const double dx = dot(axes[k], camera.right()), dy = -dot(axes[k], camera.up());
    canvas.polyline({ox, ox + length * dx}, {oy, oy + length * dy}, std::max(1.0, fs / 12.0), kBlack, plot);
    const double reach = length + 0.55 * fs;
    canvas.text(names[k], std::max(8, fs * 4 / 5), static_cast<int>(std::lround(ox + reach * dx)),
                static_cast<int>(std::lround(oy + reach * dy)), {0.5, 0.5}, kBlack);
  }
}

void paint_plane(Canvas& canvas, Renderer& renderer, const FrameSpec& spec, const FrameData& frame,
                 const FrameTitles& titles, const std::string& note) {
  const FrameLayout layout = layout_frame(spec.width, spec.height, spec.view, spec.field, spec.font_px);
  canvas.disc_layer(renderer, disc_scene(spec, layout, frame));
  const PlotMapping mapping{spec.view, layout.plot};
  const int fs = layout.font_px;
  PlotNotes notes(canvas, layout.plot, std::max(8, fs * 4 / 5));
  if (layout.decorated && !note.empty()) notes.text(PlotNotes::TopLeft, note);
  draw_overlays(canvas, spec, frame, mapping, notes);
  notes.flush();
  if (!layout.decorated) return;
  draw_axes(canvas, layout.plot, {spec.view.xmin, spec.view.xmax, false, "x"},
            {spec.view.ymin, spec.view.ymax, false, "y"}, axes_style(fs));
  draw_titles(canvas, layout, titles, frame.time);
  if (spec.field) draw_colour_bar(canvas, layout.colour_bar, spec, fs);
}

void paint_lit(Canvas& canvas, Renderer& renderer, const FrameSpec& spec, const FrameData& particles,
               const FrameTitles& titles, const std::string& note, double time) {
  const FrameLayout layout = layout_frame(spec.width, spec.height, squared(spec.view), spec.field, spec.font_px);
  canvas.sphere_layer(renderer, sphere_scene(spec, layout, particles));
  if (!layout.decorated) return;
  const int fs = layout.font_px;
  draw_frame(canvas, layout.plot, std::max(1, fs / 16), kBlack);
  draw_orientation_triad(canvas, spec.camera, layout.plot, fs);
  draw_titles(canvas, layout, titles, time);
  if (spec.field) draw_colour_bar(canvas, layout.colour_bar, spec, fs);
  if (note.empty()) return;
  PlotNotes notes(canvas, layout.plot, std::max(8, fs * 4 / 5));
  notes.text(PlotNotes::TopLeft, note);
  notes.flush();
}

}  // namespace

std::vector<Rgb> disc_colours(const FrameSpec& spec, const FrameData& frame) {
  if (!spec.field) {
    if (!spec.overlays.interface || frame.size() == 0) return {kBlack};
    const auto mask = interface_mask(frame);
    std::vector<Rgb> colours(frame.size(), kBlack);
    for (size_t i = 0; i < frame.size(); ++i)
      if (mask[i]) colours[i] = kInterfaceColour;
    return colours;
  }
  const auto it = frame.fields.find(spec.color_by);
  if (it == frame.fields.end()) {
    std::string have;
    for (const auto& [name, values] : frame.fields) have += (have.empty() ? "" : ", ") + name;
    throw std::invalid_argument("output.frame.color_by: the frame has no field '" + spec.color_by +
                                "' (it has " + (have.empty() ? "none" : have) + ")");
  }
  const auto& values = it->second;
  if (values.size() != frame.size())
    throw std::invalid_argument("output.frame.color_by: field '" + spec.color_by + "' has " +
                                std::to_string(values.size()) + " values for " +
                                std::to_string(frame.size()) + " particles");
  const Colormap map = Colormap::named(spec.colormap);
  std::vector<Rgb> colours(values.size());
  for (size_t i = 0; i < values.size(); ++i)
    colours[i] = map.at(values[i], spec.limits[0], spec.limits[1]);
  if (colours.empty()) colours.push_back(kBlack);
  return colours;
}

DiscScene disc_scene(const FrameSpec& spec, const FrameLayout& layout, const FrameData& frame) {
  if (frame.x.size() != frame.y.size())
    throw std::invalid_argument("frame at step " + std::to_string(frame.step) + " has " +
                                std::to_string(frame.x.size()) + " x but " +
                                std::to_string(frame.y.size()) + " y positions");
  DiscScene scene;
  scene.width = spec.width;
  scene.height = spec.height;
  scene.mapping = {spec.view, layout.plot};
  scene.background = kWhite;
  scene.radius = spec.radius;
  scene.x = frame.x;
  scene.y = frame.y;
  scene.colours = disc_colours(spec, frame);
  return scene;
}

SphereScene sphere_scene(const FrameSpec& spec, const FrameLayout& layout, const FrameData& frame) {
  SphereScene scene;
  scene.width = spec.width;
  scene.height = spec.height;
  scene.viewport = layout.plot;
  scene.background = kWhite;
  scene.camera = spec.camera;
  scene.radius = kSphereScale * spec.radius;
  scene.x = frame.x;
  scene.y = frame.y;
  scene.z = frame.z.size() == frame.size() ? frame.z : std::vector<double>(frame.size(), 0.0);
  scene.colours = spec.field ? disc_colours(spec, frame) : std::vector<Rgb>{kSphereGrey};
  if (spec.view3d == View3d::HalfCut && frame.size() > 0) {
    // A vertical plane through the centre of mass, facing the camera's azimuth: seen from
    // above it shows the cut face obliquely, the rest of the drop behind it.
    const double az = spec.camera.azimuth_deg * 3.14159265358979323846 / 180.0;
    // Field colours keep their value on the cut face; grey spheres get darker faces.
    scene.cut = SphereScene::Cut{centre_of_mass(frame), {std::sin(az), 0.0, std::cos(az)},
                                 spec.field ? 1.0 : kCutFaceShade};
  }
  return scene;
}

FrameData drawn_particles(const FrameSpec& spec, const FrameData& frame) {
  if (!is_3d(frame)) return frame;
  switch (spec.view3d) {
    case View3d::Slice: {
      const double z0 = centre_of_mass(frame).z + spec.slice_offset;
      return subset(frame, slab_indices(frame, z0, spec.slice_half_width));
    }
    case View3d::HalfCut:  // the renderer cuts the spheres at the plane
    case View3d::Lit:
      return frame;
  }
  return frame;
}

std::string time_label(double time) { return "t = " + format_time(time); }

void draw_colour_bar(Canvas& canvas, const PixelRect& bar, const FrameSpec& spec, int font_px) {
  const Colormap map = Colormap::named(spec.colormap);
  canvas.gradient(bar, map);
  draw_frame(canvas, bar, 1, kBlack);
  const int tick = std::max(3, font_px / 3);
  const double lo = spec.limits[0], hi = spec.limits[1];
  int labels_right = bar.right() + 1 + tick;
  for (const Tick& t : linear_ticks(lo, hi, 5)) {
    const int row = axis_pixel_y(bar, (t.value - lo) / (hi - lo));
    canvas.fill({bar.right() + 1, row, tick, 1}, kBlack);
    const PixelRect box = canvas.text(t.label, font_px, bar.right() + 1 + tick + font_px / 4, row,
                                      {0.0, 0.5}, kBlack);
    labels_right = std::max(labels_right, box.right());
  }
  canvas.text(field_label(spec.color_by), font_px, labels_right + font_px / 3, bar.y + bar.h / 2,
              {0.0, 0.5}, kBlack, true);
}

void paint_frame(Canvas& canvas, Renderer& renderer, const FrameSpec& spec, const FrameData& frame,
                 const FrameTitles& titles) {
  validate(spec);
  if (!is_3d(frame)) {
    paint_plane(canvas, renderer, spec, frame, titles, "");
    return;
  }
  const FrameData particles = drawn_particles(spec, frame);
  const std::string note = view_note(spec, frame);
  if (spec.view3d == View3d::Slice)
    paint_plane(canvas, renderer, spec, particles, titles, note);
  else
    paint_lit(canvas, renderer, spec, particles, titles, note, frame.time);
}

Image paint_frame(Renderer& renderer, Font& font, const FrameSpec& spec, const FrameData& frame,
                  const FrameTitles& titles) {
  Image image(spec.width, spec.height, Image::Uninitialised{});  // the particle layer covers it
  RasterCanvas canvas(image, font);
  paint_frame(canvas, renderer, spec, frame, titles);
  return image;
}

}  // namespace sphdrop::render
