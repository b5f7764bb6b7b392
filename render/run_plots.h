// The plots of a run drawn from its energy.csv: the energy plot (thermal, cohesive and total
// energy against time; below it the total-energy deviation (E - E0)/KE_max on its own scale;
// kinetic energy on a log axis in its own panel) and the shape plot (aspect ratio a/b against
// time). Each is laid out once on a Canvas, so PNG and SVG come from the same code.
#pragma once

#include "render/canvas.h"
#include "render/energy_table.h"
#include "render/font.h"
#include "render/image.h"

#include <filesystem>
#include <string>

namespace sphdrop::render {

struct PlotSize {
  int width = 1000, height = 800;
  int font_px = 0;  // 0: from the size
};

/// A plot size from a physical width (mm) and resolution (dots per inch): the height is
/// `aspect` times the width, the font 7 pt.
PlotSize physical_plot_size(double width_mm, double dpi, double aspect);

/// Needs the columns time, e_kinetic, e_thermal, e_cohesive, e_total (std::runtime_error
/// naming a missing one).
void energy_plot(Canvas& canvas, const EnergyTable& table, PlotSize size, const std::string& title = "");
Image energy_plot(const EnergyTable& table, Font& font, PlotSize size = {1000, 1000},
                  const std::string& title = "");

/// Needs the columns time and aspect_ratio.
void shape_plot(Canvas& canvas, const EnergyTable& table, PlotSize size, const std::string& title = "");
Image shape_plot(const EnergyTable& table, Font& font, PlotSize size = {1000, 500},
                 const std::string& title = "");

/// (E - E0)/KE_max for each row: E0 the first finite total energy, KE_max the largest kinetic
/// energy. All NaN when KE_max is not positive.
std::vector<double> energy_deviation(const EnergyTable& table);

struct PlotOutput {
  std::filesystem::path out_dir;  // default: the run folder
  double width_mm = 0.0;          // > 0: physical size (with dpi, default 300)
  double dpi = 0.0;               // > 0: written into the files
  bool svg = false;               // also energy.svg and shape.svg
};

/// Reads run_dir/energy.csv and writes energy.png and shape.png (and their SVG versions) into
/// the output folder, with tEXt metadata. The title is the run folder's name. Returns the
/// files written.
std::vector<std::filesystem::path> write_run_plots(const std::filesystem::path& run_dir, Font& font,
                                                   const PlotOutput& output = {});

}  // namespace sphdrop::render
