// `sphdrop analyze DIR`: the measurements docs/validation.md compares with the paper, from a
// finished (or running) run directory. Prints a summary and writes DIR/analysis.json.
#include "app/commands.h"
#include "core/analysis/analysis.h"
#include "core/analysis/final_state.h"
#include "core/config/run_config.h"
#include "core/diagnostics.h"
#include "core/io/energy_table.h"
#include "core/io/vtp.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

namespace sphdrop::cli {

namespace {

namespace fs = std::filesystem;
using config::json;

const char* kHelp =
    "usage: sphdrop analyze DIR [--bin B] [--quiet]\n\n"
    "Measures a run directory (run.json, energy.csv, checkpoint.bin) and writes\n"
    "DIR/analysis.json:\n"
    "  - energy history: KE maximum and the time KE falls to 5 % of it (t95), final energies\n"
    "  - deformation D(t) = (I_yy - I_xx)/(I_yy + I_xx): zero crossings, extrema, period,\n"
    "    aspect ratios at the extrema, decay rate\n"
    "  - final state (2-D): radial number-density profile, 90 %->10 % interface width, ring\n"
    "    count, surface tension from the Laplace pressure (pair virial of the core r < R/2, and\n"
    "    the EOS value p + p_co), bulk density against the vdW coexistence density at T,\n"
    "    smoothing lengths of the outer ring against the bulk (V5)\n"
    "  --bin B   radial bin width for the profiles (default 0.25 * spacing)\n";

double interpolate(const std::vector<double>& t, const std::vector<double>& f, double at) {
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i] >= at) return f[i - 1] + (at - t[i - 1]) * (f[i] - f[i - 1]) / (t[i] - t[i - 1]);
  return f.empty() ? 0 : f.back();
}

json history(const io::EnergyTable& energy) {
  const auto& t = energy.column("time");
  json j;
  const auto diss = analysis::dissipation(t, energy.column("e_kinetic"), 0.05);
  j["ke_max"] = diss.ke_max;
  j["t_ke_max"] = diss.t_ke_max;
  j["t95_ke_dissipated"] = diss.t_dissipated;
  if (diss.t_dissipated > 0) {
    j["anisotropy_at_t95"] = interpolate(t, energy.column("anisotropy"), diss.t_dissipated);
  }
  j["final"] = {{"time", t.back()},
                {"e_kinetic", energy.column("e_kinetic").back()},
                {"ke_over_ke_max", energy.column("e_kinetic").back() / std::max(diss.ke_max, 1e-300)},
                {"anisotropy", energy.column("anisotropy").back()},
                {"aspect_ratio", energy.column("aspect_ratio").back()},
                {"t_mean", energy.column("t_mean").back()},
                {"t_min", energy.column("t_min").back()},
                {"t_max", energy.column("t_max").back()},
                {"radius", energy.column("radius").back()}};
  const auto& e = energy.column("e_total");
  double drift = 0;
  for (double v : e) drift = std::max(drift, std::fabs(v - e.front()));
  j["energy_max_abs_drift"] = drift;
  j["energy_drift_over_ke_max"] = drift / std::max(diss.ke_max, 1e-300);

  const auto& D = energy.column("deformation");
  double d_max = 0;
  for (double v : D) d_max = std::max(d_max, std::fabs(v));
  json o;
  o["max_abs_deformation"] = d_max;
  if (d_max < 1e-2) {  // a drop formation: D is noise or slight symmetry breaking, no oscillation
    j["deformation"] = o;
    return j;
  }
  const auto osc = analysis::oscillation(t, D);
  o["zero_crossings"] = osc.zero_crossings;
  json ext = json::array();
  for (const auto& x : osc.extrema)
    ext.push_back({{"time", x[0]},
                   {"deformation", x[1]},
                   {"aspect_ratio", interpolate(t, energy.column("aspect_ratio"), x[0])}});
  o["extrema"] = ext;
  o["period_estimates"] = osc.period_estimates;
  o["period"] = osc.period;
  o["decay_rate"] = osc.decay_rate;
  j["deformation"] = o;
  return j;
}

/// V22: boundary particles' tangential motion relative to the homogeneous flow while the
/// released drop is still elongated along y (from the first snapshot to the one nearest
/// 0.4 x the first zero crossing of D).
json surface_migration(const fs::path& dir, double first_zero) {
  const auto entries = io::read_pvd(dir / "particles.pvd");
  if (entries.size() < 2 || !(first_zero > 0)) return nullptr;
  const double probe = 0.4 * first_zero;
  std::size_t best = 1;
  for (std::size_t i = 1; i < entries.size(); ++i)
    if (std::fabs(entries[i].time - probe) < std::fabs(entries[best].time - probe)) best = i;
  const FrameData a = io::to_frame(io::read_vtp(dir / entries[0].file));
  const FrameData b = io::to_frame(io::read_vtp(dir / entries[best].file));
  const auto m = analysis::tangential_migration(a.x, a.y, b.x, b.y);
  return {{"from_time", a.time},
          {"to_time", b.time},
          {"boundary_particles", m.particles},
          {"mean_abs_sin_phi_before", m.mean_abs_sin_before},
          {"mean_abs_sin_phi_after", m.mean_abs_sin_after},
          {"shift_towards_y_tips", m.shift}};
}

}  // namespace

int cmd_analyze(int argc, char** argv) {
  std::string dir_arg;
  double bin = 0;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    } else if (a == "--bin" && i + 1 < argc) {
      bin = std::atof(argv[++i]);
      if (!(bin > 0)) {
        std::fprintf(stderr, "sphdrop analyze: --bin must be a positive number\n");
        return 2;
      }
    } else if (a == "--quiet") {
      quiet = true;
    } else if (dir_arg.empty() && a[0] != '-') {
      dir_arg = a;
    } else {
      std::fprintf(stderr, "sphdrop analyze: unexpected argument %s (see --help)\n", a.c_str());
      return 2;
    }
  }
  if (dir_arg.empty()) {
    std::fprintf(stderr, "sphdrop analyze: missing run directory (see --help)\n");
    return 2;
  }
  const fs::path dir = dir_arg;
  try {
    const json run = config::read_json_file((dir / "run.json").string());
    const RunConfig cfg = RunConfig::from_json(run.at("config"));
    if (bin <= 0) bin = 0.25 * cfg.initial.spacing;
    json out;
    out["run"] = dir.string();
    out["kernel"] = cfg.normalised["kernel"];
    out["history"] = history(io::EnergyTable::read(dir / "energy.csv"));
    const auto& zeros = out["history"]["deformation"];
    if (zeros.contains("zero_crossings") && !zeros["zero_crossings"].empty() &&
        fs::exists(dir / "particles.pvd"))
      out["history"]["surface_migration"] =
          surface_migration(dir, zeros["zero_crossings"][0].get<double>());
    if (cfg.physics.dimension == 2 && fs::exists(dir / "checkpoint.bin"))
      out["final_state"] = analysis::final_state(cfg, dir / "checkpoint.bin", bin);
    std::ofstream(dir / "analysis.json") << out.dump(2) << "\n";
    if (!quiet) {
      const auto& h = out["history"];
      std::printf("%s: KE max %.4g at t = %.2f; 95%% dissipated at t = %.2f; E drift %.2e of KE max\n",
                  dir.string().c_str(), h["ke_max"].get<double>(), h["t_ke_max"].get<double>(),
                  h["t95_ke_dissipated"].get<double>(), h["energy_drift_over_ke_max"].get<double>());
      const auto& o = h["deformation"];
      if (o.contains("zero_crossings") && !o["zero_crossings"].empty()) {
        std::printf("  D(t) zero crossings:");
        for (const auto& z : o["zero_crossings"]) std::printf(" %.1f", z.get<double>());
        std::printf("\n  extrema (t, a/b):");
        for (const auto& e : o["extrema"])
          std::printf(" (%.1f, %.3f)", e["time"].get<double>(), e["aspect_ratio"].get<double>());
        std::printf("\n  period %.2f, decay rate %.4g\n", o["period"].get<double>(),
                    o["decay_rate"].get<double>());
        const auto& mig = h["surface_migration"];
        if (mig.is_object())
          std::printf("  boundary particles, t = %.1f -> %.1f: mean |sin phi| %.4f -> %.4f "
                      "(%+.4f: %s the y tips)\n",
                      mig["from_time"].get<double>(), mig["to_time"].get<double>(),
                      mig["mean_abs_sin_phi_before"].get<double>(),
                      mig["mean_abs_sin_phi_after"].get<double>(),
                      mig["shift_towards_y_tips"].get<double>(),
                      mig["shift_towards_y_tips"].get<double>() > 0 ? "towards" : "away from");
      }
      if (out.contains("final_state")) {
        const auto& f = out["final_state"];
        std::printf("  final t = %.1f: R_eq %.3f, outer ring %.3f, a/b %.4f; surface rings %d "
                    "(layer %.2f); interface 90->10 %.2f (bins of one spacing)\n",
                    f["time"].get<double>(), f["radius_equivalent"].get<double>(),
                    f["radius_outer_ring"].get<double>(), f["aspect_ratio"].get<double>(),
                    f["rings"]["count"].get<int>(), f["rings"]["thickness"].get<double>(),
                    f["profile_coarse"]["width_90_10"].get<double>());
        std::printf("  core rho %.4f, T %.4f; surface tension (Laplace) virial %.3f, EOS %.3f; "
                    "h_outer/h_core %.3f\n",
                    f["core"]["rho_mean"].get<double>(), f["core"]["T_mean"].get<double>(),
                    f["surface_tension"]["laplace_virial"].get<double>(),
                    f["surface_tension"]["laplace_eos"].get<double>(),
                    f["h_outer_over_h_core"].get<double>());
        std::printf("  bulk pairing: %.1f %% of core particles have a neighbour closer than half "
                    "the mean spacing %.3f (median nearest %.3f)\n",
                    100 * f["pairing"]["core_paired_fraction"].get<double>(),
                    f["pairing"]["core_mean_spacing"].get<double>(),
                    f["pairing"]["core_median_nearest"].get<double>());
      }
      std::printf("  -> %s\n", (dir / "analysis.json").string().c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphdrop analyze: %s\n", e.what());
    return 2;
  }
  return 0;
}

}  // namespace sphdrop::cli
