#include "render/run_plots.h"

#include "render/line_plot.h"
#include "render/png_io.h"
#include "render/ticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sphdrop::render {
namespace {

struct Frame {
  int fs;
  PixelRect inner;  // where panels go
};

/// Margins for one column of panels: y labels and name on the left, x labels below, a title
/// band on top.
Frame plot_frame(PlotSize size) {
  const int fs = std::clamp(std::min(size.width, size.height * 2) / 55, 9, 64);
  const int left = 7 * fs, right = fs * 3 / 2, top = 5 * fs / 2, bottom = 4 * fs;
  return {fs, {left, top, size.width - left - right, size.height - top - bottom}};
}

AxesStyle style_for(int fs) {
  AxesStyle s;
  s.font_px = fs;
  s.tick_px = std::max(3, fs / 3);
  return s;
}

void title_band(Image& image, Font& font, const Frame& f, const std::string& title,
                const std::string& right = "") {
  if (!title.empty())
    font.draw(image, title, f.fs, f.inner.x, f.inner.y - f.fs / 2, {0.0, 1.0}, kBlack);
  if (!right.empty())
    font.draw(image, right, f.fs, f.inner.right(), f.inner.y - f.fs / 2, {1.0, 1.0}, kBlack);
}

/// "total drift 9.0e-07": (E_last - E_first) / |E_first| over the finite values.
std::string drift_label(const std::vector<double>& total) {
  double first = NAN, last = NAN;
  for (double e : total)
    if (std::isfinite(e)) {
      if (std::isnan(first)) first = e;
      last = e;
    }
  if (!std::isfinite(first) || first == 0.0) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "total drift %.1e", (last - first) / std::fabs(first));
  return typographic_minus(buffer);
}

}  // namespace

Image energy_plot(const EnergyTable& table, Font& font, PlotSize size, const std::string& title) {
  const auto& t = table.column("time");
  const Frame f = plot_frame(size);
  Image image(size.width, size.height);
  const int gap = 4 * f.fs;  // room for the upper panel's tick labels
  const int upper_h = (f.inner.h - gap) * 3 / 5;
  Panel upper{{f.inner.x, f.inner.y, f.inner.w, upper_h}, {}, {}, {}, true};
  Panel lower{{f.inner.x, f.inner.y + upper_h + gap, f.inner.w, f.inner.h - upper_h - gap}, {}, {}, {}, true};
  upper.series = {{"thermal", t, table.column("e_thermal"), series_colour(1)},
                  {"cohesive", t, table.column("e_cohesive"), series_colour(0)},
                  {"total", t, table.column("e_total"), series_colour(3)}};
  lower.series = {{"kinetic", t, table.column("e_kinetic"), series_colour(2)}};
  upper.x = lower.x = fit_axis({&t}, false, "time t");
  upper.x.name = "";
  std::vector<const std::vector<double>*> energies;
  for (const Series& s : upper.series) energies.push_back(&s.y);
  upper.y = fit_axis(energies, false, "energy");
  lower.y = fit_axis({&lower.series[0].y}, true, "kinetic energy");
  draw_panel(image, font, upper, style_for(f.fs));
  draw_panel(image, font, lower, style_for(f.fs));
  title_band(image, font, f, title.empty() ? "energy" : "energy \u2014 " + title,
             drift_label(table.column("e_total")));
  return image;
}

Image shape_plot(const EnergyTable& table, Font& font, PlotSize size, const std::string& title) {
  const auto& t = table.column("time");
  const Frame f = plot_frame(size);
  Image image(size.width, size.height);
  Panel panel{f.inner, fit_axis({&t}, false, "time t"), {}, {}, false};
  panel.series = {{"a/b", t, table.column("aspect_ratio"), series_colour(0)}};
  panel.y = fit_axis({&panel.series[0].y}, false, "aspect ratio a/b");
  draw_panel(image, font, panel, style_for(f.fs));
  title_band(image, font, f, title.empty() ? "shape" : "shape \u2014 " + title);
  return image;
}

void write_run_plots(const std::filesystem::path& run_dir, Font& font,
                     const std::filesystem::path& out_dir) {
  const EnergyTable table = EnergyTable::read(run_dir / "energy.csv");
  const auto where = out_dir.empty() ? run_dir : out_dir;
  auto folder = std::filesystem::absolute(run_dir).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();  // "DIR/"
  const std::string name = folder.filename().string();
  PngText text{{"Software", std::string("sphdrop ") + SPHDROP_VERSION},
               {"Source", (run_dir / "energy.csv").string()}};
  text["Title"] = "energy";
  write_png(where / "energy.png", energy_plot(table, font, {1000, 900}, name), text);
  text["Title"] = "shape";
  write_png(where / "shape.png", shape_plot(table, font, {1000, 500}, name), text);
}

}  // namespace sphdrop::render
