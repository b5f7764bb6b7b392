// The plots of a run drawn from its energy.csv: energy.png (kinetic, thermal, cohesive and
// total energy against time, kinetic on a log axis in its own panel) and shape.png (aspect
// ratio a/b against time).
#pragma once

#include "render/energy_table.h"
#include "render/font.h"
#include "render/image.h"

#include <filesystem>
#include <string>

namespace sphdrop::render {

struct PlotSize {
  int width = 1000, height = 800;
};

/// Needs the columns time, e_kinetic, e_thermal, e_cohesive, e_total (std::runtime_error
/// naming a missing one).
Image energy_plot(const EnergyTable& table, Font& font, PlotSize size = {1000, 900},
                  const std::string& title = "");

/// Needs the columns time and aspect_ratio.
Image shape_plot(const EnergyTable& table, Font& font, PlotSize size = {1000, 500},
                 const std::string& title = "");

/// Reads run_dir/energy.csv and writes energy.png and shape.png into `out_dir` (default: the
/// run folder), with tEXt metadata. The title is the run folder's name.
void write_run_plots(const std::filesystem::path& run_dir, Font& font,
                     const std::filesystem::path& out_dir = {});

}  // namespace sphdrop::render
