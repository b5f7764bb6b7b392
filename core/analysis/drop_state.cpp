#include "core/analysis/drop_state.h"

#include "core/analysis/capillary_theory.h"
#include "core/diagnostics.h"

#include <cmath>
#include <stdexcept>

namespace sphdrop::analysis {

namespace {

constexpr double pi = 3.14159265358979323846;

const io::PointArray& array_named(const io::Snapshot& s, const char* name, int components) {
  for (const auto& a : s.arrays)
    if (a.name == name && a.components == components) return a;
  throw std::runtime_error(std::string("snapshot at t = ") + std::to_string(s.time) +
                           " has no array '" + name + "'");
}

}  // namespace

template <int D>
Particles<D> particles_from_snapshot(const io::Snapshot& s) {
  const std::size_t n = s.points.size() / 3;
  const auto& v = array_named(s, "velocity", 3);
  const auto& U = array_named(s, "internal_energy", 1);
  const auto& m = array_named(s, "mass", 1);
  const auto& id = array_named(s, "id", 1);
  Particles<D> p;
  p.resize(n);
  for (std::size_t a = 0; a < n; ++a) {
    for (int d = 0; d < D; ++d) {
      p.x[a][d] = s.points[3 * a + d];
      p.v[a][d] = v.values[3 * a + d];
    }
    p.U[a] = U.values[a];
    p.m[a] = m.values[a];
    p.id[a] = static_cast<std::int64_t>(id.values[a]);
  }
  return p;
}

template <int D>
DropState measure_drop(const Simulation<D>& sim, double spacing, double bin) {
  const auto& p = sim.particles();
  const std::size_t n = p.size();
  const Diagnostics diag = measure(sim);
  DropState s;
  s.step = sim.step_count();
  s.time = sim.time();
  s.particles = n;
  // the drop without the vapour that has left it (every particle, while none has)
  const DropMoments drop = drop_moments(p, diag);
  const auto& com = drop.com;
  s.radius = drop.radius;
  s.aspect_inertia = diag.aspect_ratio;
  s.deformation = diag.deformation;
  s.deformation_liquid = diag.deformation_liquid;
  const double R = drop.radius;
  std::vector<unsigned char> core(n, 0);
  double kinetic2 = 0, eos_p = 0;
  std::size_t n_core = 0;
  for (std::size_t a = 0; a < n; ++a) {
    double r2 = 0;
    for (int d = 0; d < D; ++d) r2 += (p.x[a][d] - com[d]) * (p.x[a][d] - com[d]);
    if (r2 >= 0.25 * R * R) continue;
    core[a] = 1;
    ++n_core;
    kinetic2 += p.m[a] * p.v[a].squaredNorm();
    eos_p += p.p[a] + van_der_waals(sim.params()).cohesive_pressure(p.rho_bar[a]);
    s.rho_core += p.rho[a];
    s.T_core += p.T[a];
    s.h_core += p.h[a];
  }
  if (n_core == 0) return s;
  s.rho_core /= n_core;
  s.T_core /= n_core;
  s.h_core /= n_core;
  const double r_core = 0.5 * R;
  const double volume = D == 2 ? pi * r_core * r_core : 4.0 / 3.0 * pi * r_core * r_core * r_core;
  s.pressure_virial = (kinetic2 + 0.5 * sim.pair_virial(core)) / (D * volume);
  s.pressure_eos = eos_p / n_core;
  s.sigma_virial = theory::surface_tension_from_pressure(D, s.pressure_virial, R);
  s.sigma_eos = theory::surface_tension_from_pressure(D, s.pressure_eos, R);
  const double unit_volume = D == 2 ? pi : 4.0 / 3.0 * pi;
  s.radius_equimolar = std::pow(drop.mass / (unit_volume * s.rho_core), 1.0 / D);
  s.sigma_virial_equimolar =
      theory::surface_tension_from_pressure(D, s.pressure_virial, s.radius_equimolar);
  if constexpr (D == 3) {
    // the extents of the x-y projection (the plane of the l = 2 release's stretch) of the
    // liquid: a formed cube's stray corners are vapour (rho ~ 0.07 rho_core) far outside
    std::vector<double> x, y;
    for (std::size_t a = 0; a < n; ++a)
      if (p.rho[a] >= 0.25 * s.rho_core) x.push_back(p.x[a][0]), y.push_back(p.x[a][1]);
    s.extents = extent_shape(x, y);
  }
  if constexpr (D == 2) {
    std::vector<double> x(n), y(n);
    for (std::size_t a = 0; a < n; ++a) x[a] = p.x[a][0], y[a] = p.x[a][1];
    s.extents = extent_shape(x, y);
    s.rings = ring_structure(x, y, bin, spacing);
    s.layers = surface_layers(x, y, p.rho, bin);
    double h_outer = 0;
    std::size_t n_outer = 0;
    const double r_ring = s.rings.rings > 0 ? s.rings.outer_radius : s.layers.r_outer;
    for (std::size_t a = 0; a < n; ++a)
      if (std::hypot(x[a] - com[0], y[a] - com[1]) > r_ring - 0.5 * spacing)
        h_outer += p.h[a], ++n_outer;
    s.h_outer = n_outer ? h_outer / n_outer : 0;
  }
  return s;
}

template <int D>
DropState measure_snapshot(const io::Snapshot& snapshot, const PhysicsParams& params,
                           double spacing, double bin) {
  if (snapshot.dimension != D)
    throw std::runtime_error("snapshot at t = " + std::to_string(snapshot.time) + " is " +
                             std::to_string(snapshot.dimension) + "-D, the run is " +
                             std::to_string(D) + "-D");
  Simulation<D> sim(params, particles_from_snapshot<D>(snapshot), snapshot.time, snapshot.step);
  sim.refresh();
  return measure_drop(sim, spacing, bin);
}

std::vector<DropState> measure_snapshots(const std::filesystem::path& run_dir,
                                         const PhysicsParams& params, double spacing, double bin,
                                         double from, double to) {
  std::vector<DropState> out;
  for (const auto& entry : io::read_pvd(run_dir / "particles.pvd")) {
    if (to >= from && (entry.time < from - 1e-9 || entry.time > to + 1e-9)) continue;
    const io::Snapshot snap = io::read_vtp(run_dir / entry.file);
    out.push_back(params.dimension == 3 ? measure_snapshot<3>(snap, params, spacing, bin)
                                        : measure_snapshot<2>(snap, params, spacing, bin));
  }
  return out;
}

DropAverages average_states(const std::vector<DropState>& states) {
  DropAverages avg;
  avg.states = states.size();
  if (states.empty()) return avg;
  avg.from = states.front().time;
  avg.to = states.back().time;
  auto series = [&](auto get) {
    std::vector<double> v;
    v.reserve(states.size());
    for (const auto& s : states) v.push_back(get(s));
    return block_average(v);
  };
  avg.sigma_virial = series([](const DropState& s) { return s.sigma_virial; });
  avg.sigma_eos = series([](const DropState& s) { return s.sigma_eos; });
  avg.pressure_virial = series([](const DropState& s) { return s.pressure_virial; });
  avg.radius = series([](const DropState& s) { return s.radius; });
  avg.radius_equimolar = series([](const DropState& s) { return s.radius_equimolar; });
  avg.sigma_virial_equimolar =
      series([](const DropState& s) { return s.sigma_virial_equimolar; });
  avg.rho_core = series([](const DropState& s) { return s.rho_core; });
  avg.T_core = series([](const DropState& s) { return s.T_core; });
  avg.aspect_inertia = series([](const DropState& s) { return s.aspect_inertia; });
  avg.aspect_extent = series([](const DropState& s) { return s.extents.aspect_ratio; });
  avg.rings = series([](const DropState& s) { return double(s.rings.rings); });
  avg.layers = series([](const DropState& s) { return double(s.layers.layers); });
  avg.equivalent_layers = series([](const DropState& s) { return s.layers.equivalent_layers; });
  return avg;
}

template Particles<2> particles_from_snapshot<2>(const io::Snapshot&);
template Particles<3> particles_from_snapshot<3>(const io::Snapshot&);
template DropState measure_drop<2>(const Simulation<2>&, double, double);
template DropState measure_drop<3>(const Simulation<3>&, double, double);
template DropState measure_snapshot<2>(const io::Snapshot&, const PhysicsParams&, double, double);
template DropState measure_snapshot<3>(const io::Snapshot&, const PhysicsParams&, double, double);

}  // namespace sphdrop::analysis
