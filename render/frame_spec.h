// Everything needed to paint the frames of one run: canvas size, style, colouring, disc radius
// and the view box and colour limits that stay fixed for the whole run.
#pragma once

#include "core/config/run_config.h"
#include "render/view_box.h"

#include <array>
#include <string>

namespace sphdrop::render {

struct FrameSpec {
  int width = 800, height = 800;
  bool field = false;  // style "field": discs coloured by `color_by`, with a colour bar
  std::string color_by = "density";
  std::string colormap = "viridis";
  double radius = 0.3;  // disc radius in data units
  ViewBox view;
  std::array<double, 2> limits{0.0, 1.0};  // colour limits (field style)
};

/// Canvas limits the renderer accepts (the schema's bounds for output.frame.width/height).
inline constexpr int kMinFrameSide = 16;
inline constexpr int kMaxFrameSide = 8192;

/// Builds a spec from the run configuration's frame options and the run's view and limits.
/// Throws std::invalid_argument whose message starts with the offending key, e.g.
/// "output.frame.colormap: unknown colour map 'jet' (...)".
FrameSpec frame_spec(const FrameOptions& options, const ViewBox& view,
                     const std::array<double, 2>& limits);

/// The same checks for a spec built by hand.
void validate(const FrameSpec& spec);

/// Human name of a field for the colour bar, e.g. "density ρ".
std::string field_label(const std::string& field);

}  // namespace sphdrop::render
