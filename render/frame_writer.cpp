#include "render/frame_writer.h"

#include "render/frame_painter.h"
#include "render/osmesa_renderer.h"
#include "render/ticks.h"
#include "render/view3d.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace sphdrop::render {

std::string frame_file_name(long index) {
  if (index < 0) throw std::invalid_argument("negative frame index " + std::to_string(index));
  char name[48];
  std::snprintf(name, sizeof name, "frame_%05ld.png", index);
  return name;
}

static std::string joined(const double* values, int count) {
  std::ostringstream out;
  out.precision(17);
  for (int i = 0; i < count; ++i) out << (i ? " " : "") << values[i];
  return out.str();
}

PngText frame_metadata(const FrameSpec& spec, const FrameData& frame) {
  PngText text;
  text["Software"] = std::string("sphdrop ") + SPHDROP_VERSION;
  text["Time"] = joined(&frame.time, 1);
  text["Step"] = std::to_string(frame.step);
  const auto view = spec.view.as_array();
  text["View"] = joined(view.data(), 4);
  text["Style"] = spec.field ? "field " + spec.color_by + " " + spec.colormap : "paper";
  if (spec.field) text["Limits"] = joined(spec.limits.data(), 2);
  text["Particle radius"] = joined(&spec.radius, 1);
  if (frame.dimension == 3) {
    text["View3d"] = to_string(spec.view3d);
    if (spec.view3d == View3d::Slice) {
      const double slab[2] = {spec.slice_offset, spec.slice_half_width};
      text["Slice"] = joined(slab, 2);
    } else {
      const double camera[6] = {spec.camera.azimuth_deg, spec.camera.elevation_deg, spec.camera.distance,
                                spec.camera.target.x, spec.camera.target.y, spec.camera.target.z};
      text["Camera"] = joined(camera, 6);
    }
  }
  return text;
}

FrameWriter::FrameWriter(const FrameOptions& options, std::filesystem::path frames_dir, Reuse reuse,
                         std::unique_ptr<Renderer> renderer)
    : options_(options), dir_(std::move(frames_dir)), reuse_(reuse), renderer_(std::move(renderer)) {
  // Everything but the view and limits can be checked before the first frame exists.
  frame_spec(options_, options_.view ? ViewBox::from_array(*options_.view) : ViewBox{},
             options_.limits.value_or(std::array<double, 2>{0.0, 1.0}));
}

FrameWriter::~FrameWriter() = default;

void FrameWriter::settle(const FrameData& first) {
  const auto saved = load_frame_state(frame_state_path(dir_));
  FrameState state;
  if (saved && reuse_ != Reuse::Never && (reuse_ == Reuse::Always || first.step > saved->first_step)) {
    state = *saved;
  } else {
    state.view = view_around(first, options_.particle_radius);
    state.first_step = first.step;
  }
  if (options_.view) state.view = ViewBox::from_array(*options_.view);
  std::array<double, 2> limits{0.0, 1.0};
  if (options_.style == "field") {
    if (options_.limits)
      state.limits[options_.color_by] = *options_.limits;
    else if (!state.limits.count(options_.color_by))
      state.limits[options_.color_by] = field_limits(first, options_.color_by);
    limits = state.limits[options_.color_by];
  }
  Camera placement;
  if (is_3d(first)) {
    if (!state.camera) {
      const Camera fitted = fitted_camera(first, options_.particle_radius);
      state.camera = {fitted.target.x, fitted.target.y, fitted.target.z, fitted.distance};
    }
    placement.target = {(*state.camera)[0], (*state.camera)[1], (*state.camera)[2]};
    placement.distance = (*state.camera)[3];
  }
  spec_ = frame_spec(options_, state.view, limits, placement);
  save_frame_state(frame_state_path(dir_), state);
}

std::filesystem::path FrameWriter::write(const FrameData& frame, long index) {
  const auto path = dir_ / frame_file_name(index);
  if (!spec_) settle(frame);
  if (!renderer_) renderer_ = std::make_unique<OsmesaRenderer>();
  const Image image = paint_frame(*renderer_, font_, *spec_, frame, {"", caption_, ""});
  write_png(path, image, frame_metadata(*spec_, frame));
  return path;
}

}  // namespace sphdrop::render
