#include "render/run_plots.h"

#include "render/line_plot.h"
#include "render/png_io.h"
#include "render/svg_canvas.h"
#include "render/ticks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace sphdrop::render {
namespace {

struct Frame {
  int fs;
  PixelRect inner;  // where panels go
};

/// Margins for one column of panels: y labels and name on the left, x labels below, a title
/// band on top.
Frame plot_frame(PlotSize size) {
  const int fs = size.font_px > 0 ? size.font_px
                                  : std::clamp(std::min(size.width, size.height * 2) / 55, 9, 64);
  const int left = 7 * fs, right = fs * 3 / 2, top = 5 * fs / 2, bottom = 4 * fs;
  return {fs, {left, top, size.width - left - right, size.height - top - bottom}};
}

AxesStyle style_for(int fs) {
  AxesStyle s;
  s.font_px = fs;
  s.tick_px = std::max(3, fs / 3);
  return s;
}

void title_band(Canvas& canvas, const Frame& f, const std::string& title, const std::string& right = "") {
  if (!title.empty())
    canvas.text(title, f.fs, f.inner.x, f.inner.y - f.fs / 2, {0.0, 1.0}, kBlack);
  if (!right.empty())
    canvas.text(right, f.fs, f.inner.right(), f.inner.y - f.fs / 2, {1.0, 1.0}, kBlack);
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

void check_size(PlotSize size) {
  if (size.width < 200 || size.height < 150 || size.width > 10000 || size.height > 10000)
    throw std::invalid_argument("plot size " + std::to_string(size.width) + "x" +
                                std::to_string(size.height) + " outside 200..10000 x 150..10000 pixels");
}

}  // namespace

PlotSize physical_plot_size(double width_mm, double dpi, double aspect) {
  if (!(width_mm >= 20 && width_mm <= 1000)) throw std::invalid_argument("--width-mm: must be 20..1000");
  if (!(dpi >= 50 && dpi <= 2400)) throw std::invalid_argument("--dpi: must be 50..2400");
  PlotSize size;
  size.width = static_cast<int>(std::lround(width_mm / 25.4 * dpi));
  size.height = static_cast<int>(std::lround(size.width * aspect));
  size.font_px = static_cast<int>(std::lround(7.0 / 72.0 * dpi));
  return size;
}

std::vector<double> energy_deviation(const EnergyTable& table) {
  const auto& total = table.column("e_total");
  const auto& kinetic = table.column("e_kinetic");
  double e0 = NAN, ke_max = 0;
  for (double e : total)
    if (std::isfinite(e)) {
      e0 = e;
      break;
    }
  for (double k : kinetic)
    if (std::isfinite(k)) ke_max = std::max(ke_max, k);
  std::vector<double> deviation(total.size(), NAN);
  if (!(ke_max > 0) || !std::isfinite(e0)) return deviation;
  for (size_t i = 0; i < total.size(); ++i) deviation[i] = (total[i] - e0) / ke_max;
  return deviation;
}

void energy_plot(Canvas& canvas, const EnergyTable& table, PlotSize size, const std::string& title) {
  check_size(size);
  const auto& t = table.column("time");
  const Frame f = plot_frame(size);
  // Three panels sharing the time axis: energies, the deviation, kinetic energy (log).
  const int gap = 2 * f.fs;
  const int usable = f.inner.h - 2 * gap;
  const int energies_h = usable * 2 / 5, deviation_h = usable / 4;
  const int kinetic_h = usable - energies_h - deviation_h;
  Panel energies{{f.inner.x, f.inner.y, f.inner.w, energies_h}, {}, {}, {}, true};
  Panel deviation{{f.inner.x, energies.rect.bottom() + gap, f.inner.w, deviation_h}, {}, {}, {}, false};
  Panel kinetic{{f.inner.x, deviation.rect.bottom() + gap, f.inner.w, kinetic_h}, {}, {}, {}, true};
  energies.series = {{"thermal", t, table.column("e_thermal"), series_colour(1)},
                     {"cohesive", t, table.column("e_cohesive"), series_colour(0)},
                     {"total", t, table.column("e_total"), series_colour(3)}};
  deviation.series = {{"(E \u2212 E\u2080)/KE_max", t, energy_deviation(table), series_colour(3)}};
  kinetic.series = {{"kinetic", t, table.column("e_kinetic"), series_colour(2)}};
  energies.x = deviation.x = kinetic.x = fit_axis({&t}, false, "time t");
  energies.x.name = deviation.x.name = "";
  std::vector<const std::vector<double>*> values;
  for (const Series& s : energies.series) values.push_back(&s.y);
  energies.y = fit_axis(values, false, "energy");
  deviation.y = fit_axis({&deviation.series[0].y}, false, "(E \u2212 E\u2080)/KE_max");
  kinetic.y = fit_axis({&kinetic.series[0].y}, true, "kinetic energy");
  for (const Panel* p : {&energies, &deviation, &kinetic}) draw_panel(canvas, *p, style_for(f.fs));
  title_band(canvas, f, title.empty() ? "energy" : "energy \u2014 " + title,
             drift_label(table.column("e_total")));
}

Image energy_plot(const EnergyTable& table, Font& font, PlotSize size, const std::string& title) {
  Image image(size.width, size.height);
  RasterCanvas canvas(image, font);
  energy_plot(canvas, table, size, title);
  return image;
}

void shape_plot(Canvas& canvas, const EnergyTable& table, PlotSize size, const std::string& title) {
  check_size(size);
  const auto& t = table.column("time");
  const Frame f = plot_frame(size);
  Panel panel{f.inner, fit_axis({&t}, false, "time t"), {}, {}, false};
  panel.series = {{"a/b", t, table.column("aspect_ratio"), series_colour(0)}};
  panel.y = fit_axis({&panel.series[0].y}, false, "aspect ratio a/b");
  draw_panel(canvas, panel, style_for(f.fs));
  title_band(canvas, f, title.empty() ? "shape" : "shape \u2014 " + title);
}

Image shape_plot(const EnergyTable& table, Font& font, PlotSize size, const std::string& title) {
  Image image(size.width, size.height);
  RasterCanvas canvas(image, font);
  shape_plot(canvas, table, size, title);
  return image;
}

std::vector<std::filesystem::path> write_run_plots(const std::filesystem::path& run_dir, Font& font,
                                                   const PlotOutput& output) {
  const EnergyTable table = EnergyTable::read(run_dir / "energy.csv");
  const auto where = output.out_dir.empty() ? run_dir : output.out_dir;
  auto folder = std::filesystem::absolute(run_dir).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();  // "DIR/"
  const std::string name = folder.filename().string();
  const double dpi = output.width_mm > 0 && output.dpi <= 0 ? 300.0 : output.dpi;
  const PlotSize energy_size = output.width_mm > 0 ? physical_plot_size(output.width_mm, dpi, 1.0) : PlotSize{1000, 1000};
  const PlotSize shape_size = output.width_mm > 0 ? physical_plot_size(output.width_mm, dpi, 0.5) : PlotSize{1000, 500};
  PngText text{{"Software", std::string("sphdrop ") + SPHDROP_VERSION},
               {"Source", (run_dir / "energy.csv").string()}};
  std::vector<std::filesystem::path> written;
  struct Plot {
    const char* stem;
    PlotSize size;
    void (*draw)(Canvas&, const EnergyTable&, PlotSize, const std::string&);
  };
  for (const Plot& plot : {Plot{"energy", energy_size, &energy_plot}, Plot{"shape", shape_size, &shape_plot}}) {
    Image image(plot.size.width, plot.size.height);
    RasterCanvas raster(image, font);
    plot.draw(raster, table, plot.size, name);
    text["Title"] = plot.stem;
    written.push_back(where / (std::string(plot.stem) + ".png"));
    write_png(written.back(), image, text, 3, dpi);
    if (!output.svg) continue;
    SvgCanvas svg(font, plot.size.width, plot.size.height, dpi);
    plot.draw(svg, table, plot.size, name);
    written.push_back(where / (std::string(plot.stem) + ".svg"));
    write_file_atomic(written.back(), svg.document());
  }
  return written;
}

}  // namespace sphdrop::render
