// `sphdrop analyze DIR`: the measurements docs/validation.md compares with the paper, from a
// finished (or running) run directory. Prints a summary and writes DIR/analysis.json.
#include "app/commands.h"
#include "core/analysis/analysis.h"
#include "core/analysis/capillary_theory.h"
#include "core/analysis/drop_state.h"
#include "core/analysis/final_state.h"
#include "core/analysis/oscillation_fit.h"
#include "core/analysis/statistics.h"
#include "core/config/run_config.h"
#include "core/diagnostics.h"
#include "core/io/energy_table.h"
#include "core/io/vtp.h"

#include <algorithm>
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
    "  - deformation D(t) = (I_yy - I_xx)/(I_yy + I_xx) of the liquid (energy.csv's\n"
    "    deformation_liquid; every particle's for runs older than that column): zero\n"
    "    crossings, extrema, period, aspect ratios at the extrema, decay rate\n"
    "  - final state (2-D): radial number-density profile, 90 %->10 % interface width, ring\n"
    "    count, surface tension from the Laplace pressure (pair virial of the core r < R/2, and\n"
    "    the EOS value p + p_co), bulk density against the vdW coexistence density at T,\n"
    "    smoothing lengths of the outer ring against the bulk (V5)\n"
    "  - time window (from the snapshots, each re-evaluated with the run's physics): surface\n"
    "    tension (Laplace, pair virial and EOS), core pressure, density and temperature, radius,\n"
    "    a/b by inertia and by particle extents, ring count and density-deficit layers, each\n"
    "    time-averaged with its blocking standard error; T_mean of energy.csv likewise\n"
    "  - D(t) fitted by damped cosines (exponential and linear envelope) with uncertainties,\n"
    "    and the linear theory: capillary frequency and viscous damping rate of the n = 2 mode\n"
    "    from the window's sigma, rho and R (docs/theory.md)\n"
    "  --bin B          radial bin width for the profiles (default 0.25 * spacing)\n"
    "  --window A:B     time window of the averages (default: the whole run if D(t)\n"
    "                   oscillates, else its second half); A or B may be left empty\n"
    "  --fit FROM:TO    time range of the D(t) fits (default: the whole run)\n"
    "  --no-snapshots   skip the time window (faster)\n";

double interpolate(const std::vector<double>& t, const std::vector<double>& f, double at) {
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i] >= at) return f[i - 1] + (at - t[i - 1]) * (f[i] - f[i - 1]) / (t[i] - t[i - 1]);
  return f.empty() ? 0 : f.back();
}

/// The energy.csv columns of the drop's shape: those of its liquid where the run wrote them
/// (since 2026-12-23), else those of every particle (identical while no particle is vapour).
struct ShapeColumns {
  const char* deformation;
  const char* aspect_ratio;
};
ShapeColumns shape_columns(const io::EnergyTable& energy) {
  if (energy.has("deformation_liquid") && energy.has("aspect_ratio_liquid"))
    return {"deformation_liquid", "aspect_ratio_liquid"};
  return {"deformation", "aspect_ratio"};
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
  for (const char* liquid : {"aspect_ratio_liquid", "deformation_liquid", "radius_liquid"})
    if (energy.has(liquid)) j["final"][liquid] = energy.column(liquid).back();
  const auto& e = energy.column("e_total");
  double drift = 0;
  for (double v : e) drift = std::max(drift, std::fabs(v - e.front()));
  j["energy_max_abs_drift"] = drift;
  j["energy_drift_over_ke_max"] = drift / std::max(diss.ke_max, 1e-300);

  const ShapeColumns shape = shape_columns(energy);
  const auto& D = energy.column(shape.deformation);
  double d_max = 0;
  for (double v : D) d_max = std::max(d_max, std::fabs(v));
  json o;
  o["column"] = shape.deformation;
  o["max_abs_deformation"] = d_max;
  if (energy.has("liquid_fraction")) {
    const auto& f = energy.column("liquid_fraction");
    o["liquid_fraction_min"] = *std::min_element(f.begin(), f.end());
  }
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
                   {"aspect_ratio", interpolate(t, energy.column(shape.aspect_ratio), x[0])}});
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

json to_json(const analysis::BlockAverage& b) {
  return {{"mean", b.mean},
          {"error", b.std_error},
          {"naive_error", b.naive_error},
          {"std_dev", b.std_dev},
          {"samples", b.samples},
          {"block_size", b.block_size},
          {"converged", b.converged}};
}

json to_json(const analysis::OscillationFit& f) {
  return {{"ok", f.ok},
          {"from", f.t_start},
          {"to", f.t_end},
          {"samples", f.samples},
          {"period", f.period},
          {"period_error", f.period_error},
          {"omega", f.omega},
          {"omega_error", f.omega_error},
          {"damping", f.damping},
          {"damping_error", f.damping_error},
          {"amplitude", f.amplitude},
          {"amplitude_error", f.amplitude_error},
          {"offset", f.offset},
          {"offset_error", f.offset_error},
          {"phase", f.phase},
          {"rms_residual", f.rms_residual},
          {"residual_autocorrelation_samples", f.residual_tau}};
}

/// D(t) fitted with both envelopes on [from, to] (to <= from: to the end).
json deformation_fits(const io::EnergyTable& energy, double from, double to) {
  const auto& t = energy.column("time");
  const auto& D = energy.column(shape_columns(energy).deformation);
  const auto ex = analysis::fit_oscillation(t, D, analysis::Envelope::Exponential, from, to);
  const auto li = analysis::fit_oscillation(t, D, analysis::Envelope::Linear, from, to);
  json j;
  j["exponential"] = to_json(ex);
  j["exponential"]["model"] = "D = c + A exp(-damping s) cos(omega s + phase), s = t - from";
  j["linear"] = to_json(li);
  j["linear"]["model"] = "D = c + A (1 - damping s) cos(omega s + phase), s = t - from";
  j["linear"]["amplitude_loss_per_half_period"] = li.amplitude * li.damping * 0.5 * li.period;
  j["better_envelope"] = ex.rms_residual <= li.rms_residual ? "exponential" : "linear";
  return j;
}

json to_json(const analysis::DropAverages& a) {
  return {{"from", a.from},
          {"to", a.to},
          {"states", a.states},
          {"sigma_virial", to_json(a.sigma_virial)},
          {"sigma_eos", to_json(a.sigma_eos)},
          {"pressure_virial", to_json(a.pressure_virial)},
          {"radius", to_json(a.radius)},
          {"radius_equimolar", to_json(a.radius_equimolar)},
          {"sigma_virial_equimolar", to_json(a.sigma_virial_equimolar)},
          {"rho_core", to_json(a.rho_core)},
          {"T_core", to_json(a.T_core)},
          {"aspect_ratio_inertia", to_json(a.aspect_inertia)},
          {"aspect_ratio_extent", to_json(a.aspect_extent)},
          {"rings", to_json(a.rings)},
          {"deficit_layers", to_json(a.layers)},
          {"deficit_equivalent_layers", to_json(a.equivalent_layers)}};
}

json series_json(const std::vector<analysis::DropState>& states) {
  json j;
  auto column = [&](const char* name, auto get) {
    std::vector<double> v;
    for (const auto& s : states) v.push_back(get(s));
    j[name] = v;
  };
  using S = analysis::DropState;
  column("time", [](const S& s) { return s.time; });
  column("sigma_virial", [](const S& s) { return s.sigma_virial; });
  column("sigma_eos", [](const S& s) { return s.sigma_eos; });
  column("pressure_virial", [](const S& s) { return s.pressure_virial; });
  column("radius", [](const S& s) { return s.radius; });
  column("radius_equimolar", [](const S& s) { return s.radius_equimolar; });
  column("sigma_virial_equimolar", [](const S& s) { return s.sigma_virial_equimolar; });
  column("rho_core", [](const S& s) { return s.rho_core; });
  column("T_core", [](const S& s) { return s.T_core; });
  column("deformation", [](const S& s) { return s.deformation; });
  column("deformation_liquid", [](const S& s) { return s.deformation_liquid; });
  column("aspect_ratio_inertia", [](const S& s) { return s.aspect_inertia; });
  column("aspect_ratio_extent", [](const S& s) { return s.extents.aspect_ratio; });
  column("rings", [](const S& s) { return s.rings.rings; });
  column("deficit_layers", [](const S& s) { return s.layers.layers; });
  column("deficit_equivalent_layers", [](const S& s) { return s.layers.equivalent_layers; });
  column("h_outer_over_h_core", [](const S& s) { return s.h_core > 0 ? s.h_outer / s.h_core : 0; });
  return j;
}

/// The linear theory of the n = 2 mode with the window's sigma, rho and R, against the fits.
json theory_json(const RunConfig& cfg, const analysis::DropAverages& a, const json& fits) {
  const int d = cfg.physics.dimension;
  const double sigma = a.sigma_virial.mean, rho = a.rho_core.mean, R = a.radius.mean;
  if (!(sigma > 0) || !(rho > 0) || !(R > 0)) return nullptr;
  const double omega = analysis::theory::capillary_frequency(d, 2, sigma, rho, R);
  // omega ~ sqrt(sigma / (rho R^3)): relative errors add in quadrature with weights 1/2, 3/2
  const double rel = std::sqrt(std::pow(0.5 * a.sigma_virial.std_error / sigma, 2) +
                               std::pow(0.5 * a.rho_core.std_error / rho, 2) +
                               std::pow(1.5 * a.radius.std_error / R, 2));
  const double nu = cfg.physics.shear_viscosity / rho;
  const double gamma = analysis::theory::viscous_damping_rate(d, 2, nu, R);
  json j = {{"dimension", d},
            {"mode", 2},
            {"sigma", sigma},
            {"rho", rho},
            {"radius", R},
            {"omega_capillary", omega},
            {"omega_capillary_error", omega * rel},
            {"period_capillary", 2 * M_PI / omega},
            {"period_capillary_error", 2 * M_PI / omega * rel},
            {"shear_viscosity", cfg.physics.shear_viscosity},
            {"gamma_viscous", gamma}};
  if (fits.is_object() && fits["exponential"]["ok"].get<bool>()) {
    const auto& ex = fits["exponential"];
    const double w = ex["omega"].get<double>(), w_err = ex["omega_error"].get<double>();
    j["omega_over_theory"] = w / omega;
    j["omega_over_theory_error"] = w / omega * std::hypot(w_err / w, rel);
    // sigma that the measured frequency implies, for comparison with the virial value
    j["sigma_from_frequency"] = analysis::theory::surface_tension_from_frequency(d, 2, w, rho, R);
    j["gamma_measured_over_viscous"] = ex["damping"].get<double>() / gamma;
  }
  return j;
}

/// Parses "A:B" (either side may be empty) into [from, to]; empty sides keep the defaults.
void parse_range(const std::string& text, double& from, double& to) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw std::runtime_error("expected FROM:TO, got '" + text + "'");
  auto number = [&](const std::string& part, double& out) {
    if (part.empty()) return;
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (*end || !std::isfinite(v)) throw std::runtime_error("not a number: '" + part + "'");
    out = v;
  };
  number(text.substr(0, colon), from);
  number(text.substr(colon + 1), to);
}

}  // namespace

int cmd_analyze(int argc, char** argv) {
  std::string dir_arg, window_arg, fit_arg;
  double bin = 0;
  bool quiet = false, snapshots = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    } else if ((a == "--window" || a == "--fit") && i + 1 < argc) {
      (a == "--window" ? window_arg : fit_arg) = argv[++i];
      try {
        double lo = 0, hi = 0;
        parse_range(a == "--window" ? window_arg : fit_arg, lo, hi);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "sphdrop analyze: %s: %s\n", a.c_str(), e.what());
        return 2;
      }
    } else if (a == "--no-snapshots") {
      snapshots = false;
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
    const io::EnergyTable energy = io::EnergyTable::read(dir / "energy.csv");
    out["history"] = history(energy);
    const auto& times = energy.column("time");
    const bool oscillates = out["history"]["deformation"].contains("zero_crossings");
    if (oscillates) {
      double from = times.front(), to = times.back();
      if (!fit_arg.empty()) parse_range(fit_arg, from, to);
      out["history"]["deformation"]["fit"] = deformation_fits(energy, from, to);
    }
    // time window: the whole oscillation, or the second half of a formation run
    double w_from = oscillates ? times.front() : 0.5 * (times.front() + times.back());
    double w_to = times.back();
    if (!window_arg.empty()) parse_range(window_arg, w_from, w_to);
    {
      std::vector<double> T_window;
      const auto& T_mean = energy.column("t_mean");
      for (std::size_t i = 0; i < times.size(); ++i)
        if (times[i] >= w_from && times[i] <= w_to) T_window.push_back(T_mean[i]);
      out["history"]["t_mean_window"] = to_json(analysis::block_average(T_window));
      out["history"]["t_mean_window"]["from"] = w_from;
      out["history"]["t_mean_window"]["to"] = w_to;
    }
    if (snapshots && fs::exists(dir / "particles.pvd")) {
      const auto states = analysis::measure_snapshots(dir, cfg.physics, cfg.initial.spacing, bin,
                                                      w_from, w_to);
      if (!states.empty()) {
        const auto averages = analysis::average_states(states);
        out["window"] = to_json(averages);
        out["window"]["series"] = series_json(states);
        if (oscillates) {
          out["theory"] = theory_json(cfg, averages, out["history"]["deformation"]["fit"]);
          // a/b by extents at the extrema of D, from the nearest snapshot
          for (auto& e : out["history"]["deformation"]["extrema"]) {
            const double te = e["time"].get<double>();
            const analysis::DropState* near = &states.front();
            for (const auto& st : states)
              if (std::fabs(st.time - te) < std::fabs(near->time - te)) near = &st;
            e["aspect_ratio_extent"] = near->extents.aspect_ratio;
            e["snapshot_time"] = near->time;
          }
        }
      }
    }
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
        if (o.contains("fit")) {
          const auto& ex = o["fit"]["exponential"];
          const auto& li = o["fit"]["linear"];
          std::printf("  fit (exponential envelope): period %.3f +- %.3f, gamma %.5f +- %.5f, "
                      "rms %.2e%s\n",
                      ex["period"].get<double>(), ex["period_error"].get<double>(),
                      ex["damping"].get<double>(), ex["damping_error"].get<double>(),
                      ex["rms_residual"].get<double>(), ex["ok"].get<bool>() ? "" : " (not ok)");
          std::printf("  fit (linear envelope): period %.3f +- %.3f, amplitude loss %.4f per "
                      "half-period, rms %.2e%s\n",
                      li["period"].get<double>(), li["period_error"].get<double>(),
                      li["amplitude_loss_per_half_period"].get<double>(),
                      li["rms_residual"].get<double>(), li["ok"].get<bool>() ? "" : " (not ok)");
        }
        if (out.contains("theory") && out["theory"].is_object()) {
          const auto& th = out["theory"];
          std::printf("  theory (n = 2, sigma %.3f, rho %.4f, R %.3f): period %.2f +- %.2f, "
                      "viscous gamma %.5f\n",
                      th["sigma"].get<double>(), th["rho"].get<double>(),
                      th["radius"].get<double>(), th["period_capillary"].get<double>(),
                      th["period_capillary_error"].get<double>(),
                      th["gamma_viscous"].get<double>());
        }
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
      if (out.contains("window")) {
        const auto& w = out["window"];
        auto pm = [&](const char* key) {
          return std::make_pair(w[key]["mean"].get<double>(), w[key]["error"].get<double>());
        };
        const auto sv = pm("sigma_virial"), se = pm("sigma_eos"), tc = pm("T_core");
        const auto rg = pm("rings"), ly = pm("deficit_layers");
        std::printf("  window t = %.1f..%.1f (%d snapshots): sigma virial %.4f +- %.4f, EOS "
                    "%.4f +- %.4f; T_core %.5f +- %.5f; rings %.2f +- %.2f, deficit layers "
                    "%.2f +- %.2f\n",
                    w["from"].get<double>(), w["to"].get<double>(), w["states"].get<int>(),
                    sv.first, sv.second, se.first, se.second, tc.first, tc.second, rg.first,
                    rg.second, ly.first, ly.second);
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
