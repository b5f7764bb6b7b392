// The combined figure of a sweep: each point's final snapshot side by side, in one view box, in
// the figure-1 layout of render/sheet.h (two columns of 600 px panels) for up to 6 points and a
// square-ish grid of smaller panels beyond. Captions name the point's varied values (the kernel
// caption "D = 3, k = 0.9, ε = 0.6" when only kernel settings vary, as in the paper).
#pragma once

#include "sweep/sweep_spec.h"

#include <filesystem>
#include <string>
#include <vector>

namespace sphdrop::sweep {

struct SheetEntry {
  std::filesystem::path run;  // a run folder with particle snapshots
  std::string caption;
};

/// A point's caption (see the file comment).
std::string point_caption(const SweepPlan& plan, const SweepPoint& point);

/// Panel side and column count for `n` panels: 600 px in 2 columns up to 6, else ceil(sqrt(n))
/// columns of max(160, 2400 / columns) px.
struct SheetGrid {
  int panel_px = 600;
  int columns = 2;
};
SheetGrid sheet_grid(std::size_t n);

/// Renders the entries (OSMesa) into a PNG at `out`. Throws std::invalid_argument without
/// entries and what render::plan_sheet throws for unreadable runs.
void write_sweep_sheet(const std::vector<SheetEntry>& entries, const std::filesystem::path& out);

}  // namespace sphdrop::sweep
