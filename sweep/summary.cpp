#include "sweep/summary.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sphdrop::sweep {
namespace fs = std::filesystem;

namespace {

json read_json_or_null(const fs::path& file) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return nullptr;
  try {
    return config::read_json_file(file.string());
  } catch (const std::exception&) {
    return nullptr;  // half-written or damaged: treated as absent
  }
}

std::string number_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_number() || v.is_boolean()) return v.dump();
  if (v.is_string()) return v.get<std::string>();
  return "";
}

std::string cell_at(const json& doc, const char* pointer) {
  if (!doc.is_object()) return "";
  const auto p = json::json_pointer(pointer);
  return doc.contains(p) ? number_cell(doc.at(p)) : "";
}

}  // namespace

PointResult read_point_result(const fs::path& dir, const std::string& run_name) {
  PointResult r;
  r.run = run_name;
  const json run = read_json_or_null(dir / "run.json");
  if (!run.is_object()) {
    r.status = "missing";
    return r;
  }
  r.status = run.value("status", std::string("missing"));
  if (run.contains("summary")) r.summary = run["summary"];
  if (run.contains("failure") && run["failure"].is_object())
    r.message = run["failure"].value("reason", std::string());
  r.analysis = read_json_or_null(dir / "analysis.json");
  return r;
}

const std::vector<AnalysisColumn>& analysis_columns() {
  static const std::vector<AnalysisColumn> columns = {
      {"ke_max", "/history/ke_max"},
      {"t95_ke_dissipated", "/history/t95_ke_dissipated"},
      {"energy_drift_over_ke_max", "/history/energy_drift_over_ke_max"},
      {"radius_equivalent", "/final_state/radius_equivalent"},
      {"radius_outer_ring", "/final_state/radius_outer_ring"},
      {"surface_rings", "/final_state/rings/count"},
      {"interface_width_90_10", "/final_state/profile_coarse/width_90_10"},
      {"rho_core", "/final_state/core/rho_mean"},
      {"T_core", "/final_state/core/T_mean"},
      {"surface_tension_virial", "/final_state/surface_tension/laplace_virial"},
      {"surface_tension_eos", "/final_state/surface_tension/laplace_eos"},
      {"h_outer_over_h_core", "/final_state/h_outer_over_h_core"},
      {"core_paired_fraction", "/final_state/pairing/core_paired_fraction"},
      {"oscillation_period", "/history/deformation/period"},
      {"oscillation_decay_rate", "/history/deformation/decay_rate"},
  };
  return columns;
}

const std::vector<std::string>& summary_columns() {
  static const std::vector<std::string> columns = {
      "particles", "step",   "time",  "wall_seconds", "energy_rel_drift", "aspect_ratio",
      "radius",    "t_mean", "rho_max", "h_min",      "h_max"};
  return columns;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string summary_csv(const SweepPlan& plan, const std::vector<PointResult>& results) {
  if (results.size() != plan.points.size())
    throw std::invalid_argument("summary_csv: " + std::to_string(results.size()) + " results for " +
                                std::to_string(plan.points.size()) + " points");
  std::ostringstream out;
  std::vector<std::string> header = {"point", "run"};
  header.insert(header.end(), plan.keys.begin(), plan.keys.end());
  header.push_back("status");
  header.insert(header.end(), summary_columns().begin(), summary_columns().end());
  for (const auto& c : analysis_columns()) header.push_back(c.name);
  header.push_back("message");
  auto write_row = [&](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) out << (i ? "," : "") << csv_field(cells[i]);
    out << "\n";
  };
  write_row(header);
  for (std::size_t i = 0; i < plan.points.size(); ++i) {
    const auto& point = plan.points[i];
    const auto& r = results[i];
    std::vector<std::string> row = {point.name, r.run};
    for (const auto& key : plan.keys)
      row.push_back(point.values.contains(key) ? value_text(point.values[key]) : "");
    row.push_back(r.status);
    for (const auto& c : summary_columns())
      row.push_back(r.summary.is_object() && r.summary.contains(c) ? number_cell(r.summary[c]) : "");
    for (const auto& c : analysis_columns()) row.push_back(cell_at(r.analysis, c.pointer));
    row.push_back(r.message);
    write_row(row);
  }
  return out.str();
}

}  // namespace sphdrop::sweep
