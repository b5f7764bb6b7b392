#include "render/sheet.h"

#include "core/config/run_config.h"
#include "render/frame_state.h"
#include "render/frame_writer.h"
#include "render/osmesa_renderer.h"
#include "render/png_io.h"
#include "render/run_directory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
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

RunConfig run_config(const RunDirectory& run, const SheetRequest& request) {
  return frame_config(run, request.overrides);
}

std::array<double, 2> merged(const std::array<double, 2>& a, const std::array<double, 2>& b) {
  return {std::min(a[0], b[0]), std::max(a[1], b[1])};
}

void check_request(const SheetRequest& r) {
  if (r.runs.empty()) throw std::invalid_argument("sheet: no run folder given");
  if (r.panel_px < 100 || r.panel_px > 4000)
    throw std::invalid_argument("--panel: " + std::to_string(r.panel_px) + " must be 100..4000 pixels");
  if (r.columns < 0 || r.columns > 16)
    throw std::invalid_argument("--columns: " + std::to_string(r.columns) + " must be 1..16");
  if (r.layout == SheetLayout::Fig2 && r.runs.size() != 1)
    throw std::invalid_argument("--layout fig2: takes one run folder, got " + std::to_string(r.runs.size()));
  if (r.layout == SheetLayout::Fig1 && !r.times.empty())
    throw std::invalid_argument("--times: applies to --layout fig2 only");
  for (double t : r.times)
    if (!std::isfinite(t)) throw std::invalid_argument("--times: not a finite time");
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

void finish_specs(SheetPlan& plan, const FrameOptions& options, const ViewBox& view,
                  const std::array<double, 2>& limits, int panel_px) {
  FrameOptions o = options;
  o.width = o.height = panel_px;
  for (auto& panel : plan.panels) {
    FrameOptions own = o;
    own.particle_radius = panel.spec.radius;  // each run keeps its own disc radius
    panel.spec = frame_spec(own, view, limits);
  }
}

SheetPlan plan_fig1(const SheetRequest& request) {
  SheetPlan plan;
  std::optional<ViewBox> view;
  std::optional<std::array<double, 2>> limits;
  FrameOptions options = RunConfig::defaults().output.frame;
  for (const auto& dir : request.runs) {
    const RunDirectory run = RunDirectory::open(dir);
    const RunConfig config = run_config(run, request);
    if (plan.panels.empty()) options = config.output.frame;  // the look of the first run
    SheetPanel panel;
    panel.frame = run.load(run.snapshots().size() - 1);
    panel.spec.radius = config.output.frame.particle_radius;
    panel.titles = {kernel_caption(run.config()), time_label(panel.frame.time)};
    const ViewBox own = view_around(panel.frame, panel.spec.radius);
    view = view ? union_of(*view, own) : own;
    if (options.style == "field") {
      const auto l = field_limits(panel.frame, options.color_by);
      limits = limits ? merged(*limits, l) : l;
    }
    plan.panels.push_back(std::move(panel));
  }
  plan.columns = request.columns ? request.columns : std::min<int>(2, static_cast<int>(plan.panels.size()));
  finish_specs(plan, options, options.view ? ViewBox::from_array(*options.view) : squared(*view),
               options.limits.value_or(limits.value_or(std::array<double, 2>{0.0, 1.0})),
               request.panel_px);
  return plan;
}

SheetPlan plan_fig2(const SheetRequest& request) {
  SheetPlan plan;
  const RunDirectory run = RunDirectory::open(request.runs.front());
  const RunConfig config = run_config(run, request);
  const FrameOptions& options = config.output.frame;
  const auto picks = pick_snapshots(run, request.times);
  for (size_t k : picks) {
    SheetPanel panel;
    panel.frame = run.load(k);
    panel.spec.radius = options.particle_radius;
    panel.titles = {time_label(panel.frame.time), ""};
    plan.panels.push_back(std::move(panel));
  }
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
  const int n = static_cast<int>(plan.panels.size());
  plan.columns = request.columns ? request.columns : static_cast<int>(std::ceil(std::sqrt(n - 1e-9)));
  finish_specs(plan, options, view, limits, request.panel_px);
  return plan;
}

}  // namespace

std::string kernel_caption(const config::json& c) {
  const double dilation = config_number(c, "/kernel/dilation");
  const double k = config_number(c, "/kernel/adke/k");
  const double eps = config_number(c, "/kernel/adke/sensitivity");
  const auto sign = c.value(config::json::json_pointer("/kernel/adke/sign"), std::string("literal"));
  return "D = " + short_number(dilation) + ", k = " + short_number(k) + ", \u03B5 = " +
         short_number(eps) + (sign == "inverted" && eps > 0 ? " (inverted sign)" : "");
}

SheetPlan plan_sheet(const SheetRequest& request) {
  check_request(request);
  return request.layout == SheetLayout::Fig1 ? plan_fig1(request) : plan_fig2(request);
}

Image compose_sheet(Renderer& renderer, Font& font, const SheetPlan& plan) {
  if (plan.panels.empty()) throw std::invalid_argument("sheet: no panels");
  const int side = plan.panels.front().spec.width;
  const int columns = std::max(1, std::min<int>(plan.columns, static_cast<int>(plan.panels.size())));
  const int rows = (static_cast<int>(plan.panels.size()) + columns - 1) / columns;
  const int gap = std::max(4, side / 40);
  Image sheet(columns * side + (columns + 1) * gap, rows * side + (rows + 1) * gap);
  for (size_t i = 0; i < plan.panels.size(); ++i) {
    const auto& p = plan.panels[i];
    const int column = static_cast<int>(i) % columns, row = static_cast<int>(i) / columns;
    sheet.paste(paint_frame(renderer, font, p.spec, p.frame, p.titles), gap + column * (side + gap),
                gap + row * (side + gap));
  }
  return sheet;
}

void write_sheet(const SheetRequest& request, const std::filesystem::path& out) {
  const SheetPlan plan = plan_sheet(request);
  OsmesaRenderer renderer;
  Font font;
  const Image sheet = compose_sheet(renderer, font, plan);
  std::string sources;
  for (const auto& run : request.runs) sources += (sources.empty() ? "" : " ") + run.string();
  write_png(out, sheet,
            {{"Software", std::string("sphdrop ") + SPHDROP_VERSION},
             {"Title", request.layout == SheetLayout::Fig1 ? "sheet fig1" : "sheet fig2"},
             {"Source", sources}});
}

}  // namespace sphdrop::render
