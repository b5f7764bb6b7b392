#include "render/frame_state.h"

#include "render/png_io.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace sphdrop::render {

using nlohmann::json;

std::optional<FrameState> load_frame_state(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    const json doc = json::parse(in);
    FrameState state;
    state.view = ViewBox::from_array(doc.at("view").get<std::array<double, 4>>());
    state.first_step = doc.value("first_step", 0L);
    if (doc.contains("limits"))
      for (const auto& [name, pair] : doc.at("limits").items())
        state.limits[name] = pair.get<std::array<double, 2>>();
    if (doc.contains("camera") && !doc.at("camera").is_null())
      state.camera = doc.at("camera").get<std::array<double, 4>>();
    if (!state.view.valid()) throw std::runtime_error("view box needs xmin < xmax, ymin < ymax");
    if (state.camera && !((*state.camera)[3] > 0 && std::isfinite((*state.camera)[3])))
      throw std::runtime_error("camera distance must be positive");
    return state;
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": not a frame state file (" + e.what() +
                             "); delete it to fit a new view");
  }
}

void save_frame_state(const std::filesystem::path& file, const FrameState& state) {
  json doc;
  doc["view"] = state.view.as_array();
  doc["first_step"] = state.first_step;
  doc["limits"] = json::object();
  for (const auto& [name, pair] : state.limits) doc["limits"][name] = pair;
  if (state.camera) doc["camera"] = *state.camera;
  write_file_atomic(file, doc.dump(2) + "\n");
}

std::array<double, 2> field_limits(const FrameData& frame, const std::string& field) {
  const auto it = frame.fields.find(field);
  if (it == frame.fields.end()) {
    std::string have;
    for (const auto& [name, values] : frame.fields) have += (have.empty() ? "" : ", ") + name;
    throw std::invalid_argument("output.frame.color_by: the frame has no field '" + field +
                                "' (it has " + (have.empty() ? "none" : have) + ")");
  }
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : it->second)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(lo <= hi))
    throw std::invalid_argument("output.frame.color_by: field '" + field + "' has no finite value");
  if (hi - lo <= 1e-12 * std::max(1.0, std::fabs(lo))) {
    const double pad = std::max(0.05 * std::fabs(lo), 1e-6);
    lo -= pad;
    hi += pad;
  }
  return {lo, hi};
}

}  // namespace sphdrop::render
