#include "sweep/sweep_sheet.h"

#include "render/font.h"
#include "render/osmesa_renderer.h"
#include "render/png_io.h"
#include "render/sheet.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sphdrop::sweep {

std::string point_caption(const SweepPlan& plan, const SweepPoint& point) {
  const bool only_kernel = !plan.keys.empty() && std::all_of(plan.keys.begin(), plan.keys.end(), [](const std::string& k) {
    return k.rfind("kernel.dilation", 0) == 0 || k.rfind("kernel.adke.", 0) == 0;
  });
  if (only_kernel && point.config.is_object()) return render::kernel_caption(point.config);
  std::string caption;
  for (auto it = point.values.begin(); it != point.values.end(); ++it) {
    const std::string& key = it.key();
    caption += (caption.empty() ? "" : ", ") + key.substr(key.rfind('.') + 1) + " = " + value_text(*it);
  }
  return caption.empty() ? point.name : caption;
}

SheetGrid sheet_grid(std::size_t n) {
  if (n <= 6) return {600, n <= 1 ? 1 : 2};
  const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)) - 1e-9));
  return {std::max(160, 2400 / columns), columns};
}

void write_sweep_sheet(const std::vector<SheetEntry>& entries, const std::filesystem::path& out) {
  if (entries.empty()) throw std::invalid_argument("sweep sheet: no run with snapshots");
  render::SheetRequest request;
  for (const auto& e : entries) request.runs.push_back(e.run);
  request.layout = render::SheetLayout::Fig1;
  const SheetGrid grid = sheet_grid(entries.size());
  request.panel_px = grid.panel_px;
  request.columns = grid.columns;
  render::SheetPlan plan = render::plan_sheet(request);
  for (std::size_t i = 0; i < plan.panels.size(); ++i) plan.panels[i].titles.left = entries[i].caption;
  render::OsmesaRenderer renderer;
  render::Font font;
  const render::Image sheet = render::compose_sheet(renderer, font, plan);
  render::write_png(out, sheet, {{"Software", std::string("sphdrop ") + SPHDROP_VERSION},
                                 {"Title", "sweep sheet"}});
}

}  // namespace sphdrop::sweep
