#include "render/frame_spec.h"

#include "render/colormap.h"

#include <cmath>
#include <map>
#include <stdexcept>

namespace sphdrop::render {

static void require(bool ok, const std::string& key, const std::string& why) {
  if (!ok) throw std::invalid_argument("output.frame." + key + ": " + why);
}

void validate(const FrameSpec& s) {
  const std::string range = "must be " + std::to_string(kMinFrameSide) + ".." +
                            std::to_string(kMaxFrameSide) + " pixels";
  require(s.width >= kMinFrameSide && s.width <= kMaxFrameSide, "width",
          std::to_string(s.width) + " " + range);
  require(s.height >= kMinFrameSide && s.height <= kMaxFrameSide, "height",
          std::to_string(s.height) + " " + range);
  try {
    Colormap::named(s.colormap);
  } catch (const std::invalid_argument& e) {
    require(false, "colormap", e.what());
  }
  require(!s.color_by.empty(), "color_by", "names no field");
  require(std::isfinite(s.radius) && s.radius > 0, "particle_radius", "must be positive");
  require(s.view.valid(), "view", "needs finite xmin < xmax and ymin < ymax");
  require(std::isfinite(s.limits[0]) && std::isfinite(s.limits[1]) && s.limits[0] < s.limits[1],
          "limits", "needs finite lo < hi");
}

FrameSpec frame_spec(const FrameOptions& o, const ViewBox& view, const std::array<double, 2>& limits) {
  require(o.style == "paper" || o.style == "field", "style",
          "unknown style '" + o.style + "' (choose paper or field)");
  FrameSpec s;
  s.width = o.width;
  s.height = o.height;
  s.field = o.style == "field";
  s.color_by = o.color_by;
  s.colormap = o.colormap;
  s.radius = o.particle_radius;
  s.view = view;
  s.limits = limits;
  validate(s);
  return s;
}

std::string field_label(const std::string& field) {
  static const std::map<std::string, std::string> names{
      {"density", "density \u03C1"},         {"temperature", "temperature T"},
      {"smoothing_length", "smoothing length h"}, {"speed", "speed |v|"},
      {"pressure", "pressure p"},             {"cohesive_density", "cohesive density"},
      {"pilot_density", "pilot density"},     {"mass", "mass m"}};
  const auto it = names.find(field);
  if (it != names.end()) return it->second;
  std::string label = field;
  for (char& c : label)
    if (c == '_') c = ' ';
  return label;
}

}  // namespace sphdrop::render
