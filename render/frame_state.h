// What must stay fixed across the frames of a run, persisted in `frames/view.json` so that a
// resumed run and `sphdrop render` use the same view box, colour limits and camera placement:
//   {"view": [xmin, xmax, ymin, ymax], "first_step": 0,
//    "limits": {"density": [lo, hi], ...}, "camera": [target x, y, z, distance]}
// ("camera" only for 3-D runs).
#pragma once

#include "core/run/frame_data.h"
#include "render/view_box.h"

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace sphdrop::render {

struct FrameState {
  ViewBox view;
  long first_step = 0;  // step of the frame the view was fitted to
  std::map<std::string, std::array<double, 2>> limits;  // colour limits by field name
  std::optional<std::array<double, 4>> camera;           // target x, y, z and distance (3-D)
};

/// nullopt when the file does not exist; throws std::runtime_error naming the file when it
/// exists but is not a valid state.
std::optional<FrameState> load_frame_state(const std::filesystem::path& file);

/// Writes atomically.
void save_frame_state(const std::filesystem::path& file, const FrameState& state);

/// Colour limits of a field: its finite minimum and maximum, widened symmetrically when they
/// are equal (a uniform field). Throws std::invalid_argument naming the field when the frame
/// lacks it or it has no finite value.
std::array<double, 2> field_limits(const FrameData& frame, const std::string& field);

}  // namespace sphdrop::render
