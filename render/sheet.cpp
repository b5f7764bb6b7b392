#include "render/sheet.h"

#include "core/config/run_config.h"
#include "render/frame_state.h"
#include "render/frame_writer.h"
#include "render/osmesa_renderer.h"
#include "render/png_io.h"
#include "render/run_directory.h"
#include "render/svg_canvas.h"
#include "render/view3d.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

namespace sphdrop::render {
namespace {

std::string short_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

double config_number(const config::json& c, const char* pointer) {
  const auto p = config::json::json_pointer(pointer);
  if (!c.contains(p) || !c.at(p).is_number())
    throw std::runtime_error(std::string("run configuration has no number at ") + pointer);
  return c.at(p).get<double>();
}

std::array<double, 2> merged(const std::array<double, 2>& a, const std::array<double, 2>& b) {
  return {std::min(a[0], b[0]), std::max(a[1], b[1])};
}

void check_request(const SheetRequest& r) {
  if (r.runs.empty()) throw std::invalid_argument("sheet: no run folder given");
  if (r.runs.size() > static_cast<size_t>(kMaxSheetRuns))
    throw std::invalid_argument("sheet: " + std::to_string(r.runs.size()) + " run folders, at most " +
                                std::to_string(kMaxSheetRuns));
  if (r.panel_px < 100 || r.panel_px > 4000)
    throw std::invalid_argument("--panel: " + std::to_string(r.panel_px) + " must be 100..4000 pixels");
  if (r.columns < 0 || r.columns > 16)
    throw std::invalid_argument("--columns: " + std::to_string(r.columns) + " must be 1..16");
  if (r.layout == SheetLayout::Fig2 && r.runs.size() != 1)
    throw std::invalid_argument("--layout fig2: takes one run folder, got " + std::to_string(r.runs.size()));
  if (r.layout == SheetLayout::Fig1 && !r.times.empty())
    throw std::invalid_argument("--times: applies to --layout fig2 only");
  if (r.times.size() > static_cast<size_t>(kMaxSheetTimes))
    throw std::invalid_argument("--times: " + std::to_string(r.times.size()) + " times, at most " +
                                std::to_string(kMaxSheetTimes));
  for (double t : r.times)
    if (!std::isfinite(t)) throw std::invalid_argument("--times: not a finite time");
  if (r.width_mm != 0 && !(r.width_mm >= 20 && r.width_mm <= 1000))
    throw std::invalid_argument("--width-mm: " + short_number(r.width_mm) + " must be 20..1000");
  if (r.dpi != 0 && !(r.dpi >= 50 && r.dpi <= 2400))
    throw std::invalid_argument("--dpi: " + short_number(r.dpi) + " must be 50..2400");
}

/// fig2's snapshot choice: the nearest to each requested time, or six spread over the run.
std::vector<size_t> pick_snapshots(const RunDirectory& run, const std::vector<double>& times) {
  std::vector<size_t> picks;
  if (!times.empty()) {
    for (double t : times) picks.push_back(run.nearest(t));
    return picks;
  }
  const double t0 = run.snapshots().front().time, t1 = run.snapshots().back().time;
  for (int i = 0; i < 6; ++i) {
    const size_t k = run.nearest(t0 + (t1 - t0) * i / 5.0);
    if (picks.empty() || picks.back() != k) picks.push_back(k);
  }
  return picks;
}

/// A snapshot's panels: one, or for a 3-D run with the `auto` view the slice and the lit view.
std::vector<View3d> views_for(const FrameData& frame, const FrameOptions& options) {
  if (!is_3d(frame)) return {View3d::Slice};
  if (options.view3d == "auto") return {View3d::Slice, View3d::Lit};
  return {parse_view3d(options.view3d)};
}

/// The panels' final specs: one view box, colour limits and camera distance for all, each
/// panel keeping its own disc radius, view and camera target.
void finish_specs(SheetPlan& plan, const FrameOptions& options, const ViewBox& view,
                  const std::array<double, 2>& limits, int panel_px, int font_px) {
  double distance = 0;
  for (const auto& panel : plan.panels)
    if (is_3d(panel.frame))
      distance = std::max(distance, fitted_camera(panel.frame, panel.spec.radius).distance);
  for (auto& panel : plan.panels) {
    FrameOptions own = options;
    own.width = own.height = panel_px;
    own.particle_radius = panel.spec.radius;
    const View3d view3d = panel.spec.view3d;
    Camera placement;
    if (is_3d(panel.frame)) {
      placement.target = centre_of_mass(panel.frame);
      placement.distance = distance;
    }
    panel.spec = frame_spec(own, view, limits, placement);
    panel.spec.view3d = view3d;
    panel.spec.font_px = font_px;
  }
}

struct Sizing {
  int panel_px, font_px;
  double dpi;
  int width_px;
};

Sizing sizing(const SheetRequest& request, int columns) {
  if (request.width_mm <= 0) return {request.panel_px, 0, request.dpi, 0};
  const double dpi = request.dpi > 0 ? request.dpi : 300.0;
  const int width_px = static_cast<int>(std::lround(request.width_mm / 25.4 * dpi));
  const int panel = panel_for_width(width_px, columns);
  if (panel < 100 || panel > 4000)
    throw std::invalid_argument("--width-mm: gives " + std::to_string(panel) +
                                " px panels at this --dpi and --columns (must be 100..4000)");
  return {panel, static_cast<int>(std::lround(7.0 / 72.0 * dpi)), dpi, width_px};
}

void add_panels(SheetPlan& plan, const FrameData& frame, const FrameOptions& options, double radius,
                const FrameTitles& titles) {
  for (View3d view : views_for(frame, options)) {
    SheetPanel panel;
    panel.frame = frame;
    panel.spec.radius = radius;
    panel.spec.view3d = view;
    panel.titles = titles;
    plan.panels.push_back(std::move(panel));
  }
}

SheetPlan plan_fig1(const SheetRequest& request) {
  SheetPlan plan;
  std::optional<ViewBox> view;
  std::optional<std::array<double, 2>> limits;
  FrameOptions options = RunConfig::defaults().output.frame;
  int panels_per_run = 1;
  for (const auto& dir : request.runs) {
    const RunDirectory run = RunDirectory::open(dir);
    const RunConfig config = frame_config(run, request.overrides);
    if (plan.panels.empty()) options = config.output.frame;  // the look of the first run
    const FrameData frame = run.load(run.snapshots().size() - 1);
    const double radius = config.output.frame.particle_radius;
    const size_t before = plan.panels.size();
    add_panels(plan, frame, options, radius, {kernel_caption(run.config()), time_label(frame.time), ""});
    panels_per_run = std::max(panels_per_run, static_cast<int>(plan.panels.size() - before));
    const ViewBox own = view_around(frame, radius);
    view = view ? union_of(*view, own) : own;
    if (options.style == "field") {
      const auto l = field_limits(frame, options.color_by);
      limits = limits ? merged(*limits, l) : l;
    }
  }
  // Two runs a row, or one run (its slice and lit view) a row.
  const int runs = static_cast<int>(request.runs.size());
  plan.columns = request.columns ? request.columns
                                 : panels_per_run > 1 ? panels_per_run : std::min(2, runs);
  const Sizing size = sizing(request, plan.columns);
  plan.dpi = size.dpi;
  plan.width_px = size.width_px;
  finish_specs(plan, options, options.view ? ViewBox::from_array(*options.view) : squared(*view),
               options.limits.value_or(limits.value_or(std::array<double, 2>{0.0, 1.0})),
               size.panel_px, size.font_px);
  return plan;
}

SheetPlan plan_fig2(const SheetRequest& request) {
  SheetPlan plan;
  const RunDirectory run = RunDirectory::open(request.runs.front());
  const RunConfig config = frame_config(run, request.overrides);
  const FrameOptions& options = config.output.frame;
  const auto picks = pick_snapshots(run, request.times);
  const std::string caption = kernel_caption(run.config());
  std::vector<SheetPanel> second_row;
  for (size_t k : picks) {
    SheetPlan one;
    const FrameData frame = run.load(k);
    add_panels(one, frame, options, options.particle_radius, {time_label(frame.time), caption, ""});
    plan.panels.push_back(std::move(one.panels[0]));
    for (size_t i = 1; i < one.panels.size(); ++i) second_row.push_back(std::move(one.panels[i]));
  }
  const int times = static_cast<int>(plan.panels.size());
  for (auto& panel : second_row) plan.panels.push_back(std::move(panel));
  // The run's own movie view when it has one, else fitted to its first snapshot.
  const auto state = load_frame_state(frame_state_path(run.path() / "frames"));
  const FrameData first = picks.front() == 0 ? plan.panels.front().frame : run.load(0);
  ViewBox view = state ? state->view : view_around(first, options.particle_radius);
  if (options.view) view = ViewBox::from_array(*options.view);
  std::array<double, 2> limits{0.0, 1.0};
  if (options.style == "field") {
    if (options.limits) limits = *options.limits;
    else if (state && state->limits.count(options.color_by)) limits = state->limits.at(options.color_by);
    else limits = field_limits(first, options.color_by);
  }
  if (request.columns) plan.columns = request.columns;
  else if (plan.panels.size() > static_cast<size_t>(times)) plan.columns = times;  // slices over lit views
  else plan.columns = static_cast<int>(std::ceil(std::sqrt(times - 1e-9)));
  const Sizing size = sizing(request, plan.columns);
  plan.dpi = size.dpi;
  plan.width_px = size.width_px;
  finish_specs(plan, options, view, limits, size.panel_px, size.font_px);
  return plan;
}

}  // namespace

SheetGrid sheet_grid(size_t count, int columns, int panel) {
  SheetGrid grid;
  const int n = static_cast<int>(count);
  const int c = std::max(1, std::min(columns, std::max(n, 1)));
  const int rows = (n + c - 1) / c;
  const int gap = std::max(4, panel / 40);
  grid.width = c * panel + (c + 1) * gap;
  grid.height = std::max(rows, 1) * panel + (std::max(rows, 1) + 1) * gap;
  for (int i = 0; i < n; ++i)
    grid.cells.push_back({gap + (i % c) * (panel + gap), gap + (i / c) * (panel + gap), panel, panel});
  return grid;
}

int panel_for_width(int width_px, int columns) {
  // width = c p + (c + 1) max(4, p / 40)
  const int c = std::max(columns, 1);
  auto width_of = [&](int panel) { return sheet_grid(static_cast<size_t>(c), c, panel).width; };
  int panel = std::max(1, static_cast<int>(std::floor(width_px / (c + (c + 1) / 40.0))));
  while (width_of(panel + 1) <= width_px) ++panel;
  while (panel > 1 && width_of(panel) > width_px) --panel;
  return panel;
}

SheetGrid plan_grid(const SheetPlan& plan) {
  if (plan.panels.empty()) throw std::invalid_argument("sheet: no panels");
  SheetGrid grid = sheet_grid(plan.panels.size(), plan.columns, plan.panels.front().spec.width);
  if (plan.width_px > grid.width) {
    const int shift = (plan.width_px - grid.width) / 2;
    for (PixelRect& cell : grid.cells) cell.x += shift;
    grid.width = plan.width_px;
  }
  return grid;
}

std::string kernel_caption(const config::json& c) {
  const double dilation = config_number(c, "/kernel/dilation");
  const double k = config_number(c, "/kernel/adke/k");
  const double eps = config_number(c, "/kernel/adke/sensitivity");
  const auto sign = c.value(config::json::json_pointer("/kernel/adke/sign"), std::string("literal"));
  return "D = " + short_number(dilation) + ", k = " + short_number(k) + ", \u03B5 = " +
         short_number(eps) + (sign == "inverted" && eps > 0 ? " (inverted sign)" : "");
}

std::string panel_letter(size_t index) {
  std::string letter;
  for (size_t i = index + 1; i > 0; i = (i - 1) / 26) letter.insert(letter.begin(), static_cast<char>('a' + (i - 1) % 26));
  return letter;
}

SheetPlan plan_sheet(const SheetRequest& request) {
  check_request(request);
  SheetPlan plan = request.layout == SheetLayout::Fig1 ? plan_fig1(request) : plan_fig2(request);
  if (request.letters)
    for (size_t i = 0; i < plan.panels.size(); ++i) plan.panels[i].titles.letter = panel_letter(i);
  return plan;
}

void compose_sheet(Canvas& canvas, Renderer& renderer, const SheetPlan& plan) {
  const SheetGrid grid = plan_grid(plan);
  for (size_t i = 0; i < plan.panels.size(); ++i) {
    const auto& p = plan.panels[i];
    canvas.begin_group(grid.cells[i].x, grid.cells[i].y);
    paint_frame(canvas, renderer, p.spec, p.frame, p.titles);
    canvas.end_group();
  }
}

Image compose_sheet(Renderer& renderer, Font& font, const SheetPlan& plan) {
  const SheetGrid grid = plan_grid(plan);
  Image sheet(grid.width, grid.height);
  RasterCanvas canvas(sheet, font);
  compose_sheet(canvas, renderer, plan);
  return sheet;
}

void write_sheet(const SheetRequest& request, const std::filesystem::path& out) {
  const SheetPlan plan = plan_sheet(request);
  OsmesaRenderer renderer;
  Font font;
  if (out.extension() == ".svg") {
    const SheetGrid grid = plan_grid(plan);
    // Sized in millimetres: exactly that wide, whatever the rounding to whole pixels.
    const double dpi = request.width_mm > 0 ? grid.width / (request.width_mm / 25.4) : plan.dpi;
    SvgCanvas svg(font, grid.width, grid.height, dpi);
    compose_sheet(svg, renderer, plan);
    write_file_atomic(out, svg.document());
    return;
  }
  const Image sheet = compose_sheet(renderer, font, plan);
  std::string sources;
  for (const auto& run : request.runs) sources += (sources.empty() ? "" : " ") + run.string();
  write_png(out, sheet,
            {{"Software", std::string("sphdrop ") + SPHDROP_VERSION},
             {"Title", request.layout == SheetLayout::Fig1 ? "sheet fig1" : "sheet fig2"},
             {"Source", sources}},
            3, plan.dpi);
}

}  // namespace sphdrop::render
