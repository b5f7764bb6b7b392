// Everything needed to paint the frames of one run: canvas size, style, colouring, disc radius,
// the 3-D view and its camera or slab, the overlays, and the view box, colour limits and camera
// placement that stay fixed for the whole run.
#pragma once

#include "core/config/run_config.h"
#include "render/camera.h"
#include "render/view_box.h"

#include <array>
#include <string>

namespace sphdrop::render {

/// What a frame of a 3-D run shows (2-D runs are always drawn as they are).
enum class View3d {
  Slice,    // the particles with |z - z0| < half width, as discs in x-y
  Lit,      // lit, depth-tested spheres seen from the camera
  HalfCut,  // the same with the half nearer the camera removed
};

/// Optional marks drawn over the particles (2-D frames and slices).
struct Overlays {
  enum class Circles { Off, Sample, All } smoothing = Circles::Off;  // radius h_a
  bool velocity = false;   // arrows with a key
  bool ellipse = false;    // the inertia-tensor ellipse, a, b and a/b printed
  bool interface = false;  // the density-deficit layer rho < 0.95 rho_bulk
  bool any() const { return smoothing != Circles::Off || velocity || ellipse || interface; }
};

struct FrameSpec {
  int width = 800, height = 800;
  bool field = false;  // style "field": discs coloured by `color_by`, with a colour bar
  std::string color_by = "density";
  std::string colormap = "viridis";
  double radius = 0.3;  // disc radius in data units
  ViewBox view;
  std::array<double, 2> limits{0.0, 1.0};  // colour limits (field style)
  View3d view3d = View3d::Slice;
  Camera camera;                // lit views: angles, distance and target
  double slice_offset = 0.0;    // z0 - z of the centre of mass
  double slice_half_width = 0.75;
  Overlays overlays;
  int font_px = 0;  // 0: from the canvas size (frame_font_px)
};

/// Canvas limits the renderer accepts (the schema's bounds for output.frame.width/height).
inline constexpr int kMinFrameSide = 16;
inline constexpr int kMaxFrameSide = 8192;

/// Builds a spec from the run configuration's frame options and the run's view, limits and
/// camera placement (target and distance; the angles come from the options). `auto` views
/// give the slice. Throws std::invalid_argument whose message starts with the offending key,
/// e.g. "output.frame.colormap: unknown colour map 'jet' (...)".
FrameSpec frame_spec(const FrameOptions& options, const ViewBox& view,
                     const std::array<double, 2>& limits, const Camera& placement = {});

/// The same checks for a spec built by hand.
void validate(const FrameSpec& spec);

/// The 3-D view an options value names ("slice", "lit", "half_cut"; "auto" gives `fallback`).
View3d parse_view3d(const std::string& name, View3d fallback = View3d::Slice);
const char* to_string(View3d view);

/// Human name of a field for the colour bar, from the field registry (core/io/fields.h), e.g.
/// "density ρ"; unknown names with their underscores as spaces.
std::string field_label(const std::string& field);

}  // namespace sphdrop::render
