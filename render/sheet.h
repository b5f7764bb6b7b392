// Figure sheets like the paper's: `fig1`, one panel per run at its final snapshot with a
// caption of its kernel settings ("D = 3, k = 0.9, ε = 0.6"), two columns (2 x 2 for four
// runs); `fig2`, one run at a sequence of times, each panel labelled with its time. Panels
// share one view box (and colour limits) so that sizes compare.
#pragma once

#include "core/config/schema.h"
#include "core/run/frame_data.h"
#include "render/font.h"
#include "render/frame_painter.h"
#include "render/image.h"
#include "render/renderer.h"

#include <filesystem>
#include <string>
#include <vector>

namespace sphdrop::render {

enum class SheetLayout { Fig1, Fig2 };

struct SheetRequest {
  std::vector<std::filesystem::path> runs;
  SheetLayout layout = SheetLayout::Fig1;
  std::vector<double> times;            // fig2; empty = six times spread over the run
  int panel_px = 600;                   // side of each (square) panel
  int columns = 0;                      // 0 = 2 (fig1) or ceil(sqrt(panels)) (fig2)
  std::vector<std::string> overrides;   // "output.frame.style=field", applied to every run
};

struct SheetPanel {
  FrameSpec spec;
  FrameData frame;
  FrameTitles titles;
};

struct SheetPlan {
  std::vector<SheetPanel> panels;
  int columns = 2;
};

/// "D = 3, k = 0.9, ε = 0.6" from a run configuration (kernel.dilation, kernel.adke.k,
/// kernel.adke.sensitivity); std::runtime_error naming a missing key.
std::string kernel_caption(const config::json& config);

/// Reads the runs and picks the snapshots. Throws std::invalid_argument for a bad request
/// (naming the option) and std::runtime_error / config::ConfigError for bad run folders.
SheetPlan plan_sheet(const SheetRequest& request);

/// Paints the panels and lays them out in a grid on white.
Image compose_sheet(Renderer& renderer, Font& font, const SheetPlan& plan);

/// plan_sheet + compose_sheet with an OSMesa renderer, written as PNG to `out`.
void write_sheet(const SheetRequest& request, const std::filesystem::path& out);

}  // namespace sphdrop::render
