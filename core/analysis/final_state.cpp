#include "core/analysis/final_state.h"

#include "core/analysis/analysis.h"
#include "core/diagnostics.h"
#include "core/io/checkpoint.h"
#include "core/simulation.h"

#include <cmath>
#include <variant>

namespace sphdrop::analysis {

using nlohmann::json;

namespace {

/// V11: where the temperature is not uniform, and whether it is a checkerboard: T by region
/// (core r < R/2; surface layer rho < 0.95 rho_bulk; sub-surface the rest).
json temperature_texture(const std::vector<double>& x, const std::vector<double>& y,
                         const std::vector<double>& T, const std::vector<double>& rho,
                         const std::vector<unsigned char>& core, double bulk_density,
                         double spacing_core) {
  const std::size_t n = x.size();
  std::vector<unsigned char> sub(n, 0), surface(n, 0);
  for (std::size_t a = 0; a < n; ++a) {
    surface[a] = rho[a] < 0.95 * bulk_density;
    sub[a] = !core[a] && !surface[a];
  }
  const double shell = 1.25 * spacing_core;  // the first neighbour shell of a hexagonal bulk
  json tex;
  for (const auto& [name, mask] : {std::pair<const char*, const std::vector<unsigned char>*>{"core", &core},
                                   {"sub_surface", &sub}, {"surface_layer", &surface}}) {
    const auto t = field_texture(x, y, T, *mask, shell);
    tex[name] = {{"particles", t.particles}, {"mean", t.mean}, {"sd", t.sd}, {"min", t.min},
                 {"max", t.max}, {"neighbour_correlation", t.neighbour_correlation},
                 {"smoothed_sd", t.smoothed_sd}};
  }
  tex["shell_radius"] = shell;
  tex["regions"] = "core r < R/2; surface layer rho < 0.95 rho_bulk; sub-surface the rest";
  return tex;
}

}  // namespace

json final_state(const RunConfig& cfg, const std::filesystem::path& checkpoint, double bin) {
  const Checkpoint<2> ck = read_checkpoint<2>(checkpoint);
  Simulation<2> sim(cfg.physics, ck.particles, ck.time, ck.step);
  sim.refresh();
  const auto& p = sim.particles();
  const std::size_t n = p.size();
  std::vector<double> x(n), y(n);
  for (std::size_t a = 0; a < n; ++a) {
    x[a] = p.x[a][0];
    y[a] = p.x[a][1];
  }
  const auto profile = radial_profile(x, y, p.m, bin);
  const auto rings = ring_structure(x, y, bin, cfg.initial.spacing);
  const auto coarse = radial_profile(x, y, p.m, cfg.initial.spacing);
  const auto sh = shape(x, y, p.m);
  const Diagnostics d = measure(sim);
  const double attraction =
      std::visit([](const auto& eos) { return eos.attraction(); }, cfg.physics.eos);
  // core region r < R/2 (R: equivalent radius), and the outer ring r > R - spacing
  const double R = sh.radius, spacing = cfg.initial.spacing;
  std::vector<unsigned char> core(n, 0);
  double area = 3.14159265358979323846 * 0.25 * R * R, kinetic = 0, eos_p = 0, rho_core = 0;
  double h_core = 0, h_outer = 0, T_core = 0;
  int n_core = 0, n_outer = 0;
  for (std::size_t a = 0; a < n; ++a) {
    const double r = std::hypot(x[a] - sh.cx, y[a] - sh.cy);
    if (r < 0.5 * R) {
      core[a] = 1;
      ++n_core;
      kinetic += p.m[a] * p.v[a].squaredNorm();
      eos_p += p.p[a] - attraction * p.rho_bar[a] * p.rho_bar[a];  // p + p_co
      rho_core += p.rho[a];
      h_core += p.h[a];
      T_core += p.T[a];
    }
    if (r > rings.outer_radius - 0.5 * spacing) {
      h_outer += p.h[a];
      ++n_outer;
    }
  }
  const double virial = sim.pair_virial(core);
  const double spacing_core = 1.0 / std::sqrt(profile.core_density / (p.m[0] > 0 ? p.m[0] : 1.0));
  const auto pairs = pairing(x, y, core, spacing_core, 0.5);
  const double p_virial = (kinetic + 0.5 * virial) / (2.0 * area);
  eos_p /= std::max(n_core, 1);
  rho_core /= std::max(n_core, 1);
  T_core /= std::max(n_core, 1);
  json j;
  j["step"] = ck.step;
  j["time"] = ck.time;
  j["particles"] = n;
  j["radius_equivalent"] = R;
  j["radius_outer_ring"] = rings.outer_radius;
  j["aspect_ratio"] = sh.aspect_ratio;
  j["profile"] = {{"bin", bin},
                  {"r", profile.r},
                  {"number_density", profile.density},
                  {"core_density", profile.core_density},
                  {"r90", profile.r90},
                  {"r10", profile.r10},
                  {"width_90_10", profile.width()}};
  j["rings"] = {{"count", rings.rings}, {"radii", rings.radii}, {"thickness", rings.thickness}};
  const auto layers = surface_layers(x, y, p.rho, bin);
  j["surface_layers"] = {{"criterion", "rho < 0.95 rho_bulk"},
                         {"layers", layers.layers},
                         {"equivalent_layers", layers.equivalent_layers},
                         {"particles", layers.deficit_particles},
                         {"bulk_density", layers.bulk_density},
                         {"r_inner", layers.r_inner},
                         {"r_mean", layers.r_mean},
                         {"r_outer", layers.r_outer}};
  j["temperature_texture"] = temperature_texture(x, y, p.T, p.rho, core, layers.bulk_density, spacing_core);
  const auto extents = extent_shape(x, y);
  j["extents"] = {{"semi_major", extents.semi_major},
                  {"semi_minor", extents.semi_minor},
                  {"aspect_ratio", extents.aspect_ratio}};
  j["profile_coarse"] = {{"bin", cfg.initial.spacing},
                         {"r90", coarse.r90},
                         {"r10", coarse.r10},
                         {"width_90_10", coarse.width()}};
  j["core"] = {{"particles", n_core},
               {"rho_mean", rho_core},
               {"T_mean", T_core},
               {"pressure_virial", p_virial},
               {"pressure_eos", eos_p},
               {"h_mean", h_core / std::max(n_core, 1)}};
  j["pairing"] = {{"core_median_nearest", pairs.median_nearest},
                  {"core_mean_spacing", spacing_core},
                  {"core_paired_fraction", pairs.paired_fraction},
                  {"threshold", "nearest neighbour closer than 0.5 x the mean spacing"}};
  j["surface_tension"] = {{"laplace_virial", R * p_virial}, {"laplace_eos", R * eos_p}};
  j["h_outer_over_h_core"] = (h_outer / std::max(n_outer, 1)) / (h_core / std::max(n_core, 1));
  try {
    const VanDerWaals* vdw = std::get_if<VanDerWaals>(&cfg.physics.eos);
    if (!vdw) throw std::domain_error("coexistence is known for the van der Waals fluid only");
    const auto coex = coexistence(*vdw, T_core);
    j["coexistence"] = {{"T", T_core},
                        {"rho_liquid", coex.rho_liquid},
                        {"bulk_over_rho_liquid", rho_core / coex.rho_liquid}};
  } catch (const std::exception&) {
  }
  j["T_uniformity"] = (d.t_max - d.t_min) / d.t_mean;
  return j;
}

}  // namespace sphdrop::analysis
