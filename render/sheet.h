// Figure sheets like the paper's: `fig1`, one panel per run at its final snapshot with a
// caption of its kernel settings ("D = 3, k = 0.9, ε = 0.6") and its time, two columns (2 x 2
// for four runs); `fig2`, one run at a sequence of times, each panel labelled with its time
// and the kernel settings. Panels share one view box (and colour limits and camera distance)
// so that sizes compare, and carry letters (a), (b), ... A 3-D run with the `auto` view gets
// two panels per snapshot, the slice and the lit view (fig1: side by side; fig2: slices in one
// row, lit views below). Sheets are sized in pixels or in millimetres at a resolution, and
// written as PNG or SVG (the same layout, vector text).
//
// The grid (sheet_grid) and the composition (compose_sheet) take any list of panels, so other
// sheets (a sweep of up to a few runs) reuse them.
#pragma once

#include "core/config/schema.h"
#include "core/run/frame_data.h"
#include "render/canvas.h"
#include "render/frame_painter.h"
#include "render/image.h"
#include "render/renderer.h"

#include <filesystem>
#include <string>
#include <vector>

namespace sphdrop::render {

enum class SheetLayout { Fig1, Fig2 };

/// Limits on a sheet request (the command line is a client like any other).
inline constexpr int kMaxSheetRuns = 16;
inline constexpr int kMaxSheetTimes = 24;

struct SheetRequest {
  std::vector<std::filesystem::path> runs;
  SheetLayout layout = SheetLayout::Fig1;
  std::vector<double> times;            // fig2; empty = six times spread over the run
  int panel_px = 600;                   // side of each (square) panel
  int columns = 0;                      // 0 = 2 (fig1) or ceil(sqrt(panels)) (fig2)
  std::vector<std::string> overrides;   // "output.frame.style=field", applied to every run
  double width_mm = 0;                  // > 0: the sheet's printed width (panels and 7 pt text follow)
  double dpi = 0;                       // > 0: the resolution (300 when only width_mm is given)
  bool letters = true;                  // panel letters (a), (b), ...
};

struct SheetPanel {
  FrameSpec spec;
  FrameData frame;
  FrameTitles titles;
};

struct SheetPlan {
  std::vector<SheetPanel> panels;
  int columns = 2;
  double dpi = 0;    // > 0: the physical resolution written into the file
  int width_px = 0;  // > 0: the sheet's exact width (sized in millimetres); the grid is centred
};

/// Where the panels go: `count` square panels of side `panel` in `columns` columns, with gaps
/// of panel/40 (at least 4 px) around and between them.
struct SheetGrid {
  int width = 0, height = 0;
  std::vector<PixelRect> cells;
};
SheetGrid sheet_grid(size_t count, int columns, int panel);

/// The panel side that makes a sheet of `columns` columns at most `width_px` wide.
int panel_for_width(int width_px, int columns);

/// The grid of a plan: sheet_grid of its panels, widened to the plan's exact width.
SheetGrid plan_grid(const SheetPlan& plan);

/// "D = 3, k = 0.9, ε = 0.6" from a run configuration (kernel.dilation, kernel.adke.k,
/// kernel.adke.sensitivity); std::runtime_error naming a missing key.
std::string kernel_caption(const config::json& config);

/// The letter of panel `index`: a, b, ..., z, aa, ab, ...
std::string panel_letter(size_t index);

/// Reads the runs and picks the snapshots. Throws std::invalid_argument for a bad request
/// (naming the option) and std::runtime_error / config::ConfigError for bad run folders.
SheetPlan plan_sheet(const SheetRequest& request);

/// Paints the panels in the plan's grid on a canvas of sheet_grid's size.
void compose_sheet(Canvas& canvas, Renderer& renderer, const SheetPlan& plan);
/// The same into a new image.
Image compose_sheet(Renderer& renderer, Font& font, const SheetPlan& plan);

/// plan_sheet + compose_sheet with an OSMesa renderer, written to `out`: SVG when its name
/// ends in .svg, PNG otherwise.
void write_sheet(const SheetRequest& request, const std::filesystem::path& out);

}  // namespace sphdrop::render
