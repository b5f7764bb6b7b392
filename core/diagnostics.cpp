#include "core/diagnostics.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>

namespace sphdrop {

double liquid_density_cut(const std::vector<double>& rho, double rho_max) {
  double dense_sum = 0;
  std::size_t dense = 0;
  for (double r : rho)
    if (r > 0.25 * rho_max) {
      dense_sum += r;
      ++dense;
    }
  return dense ? 0.25 * dense_sum / static_cast<double>(dense) : 0.0;
}

namespace {

/// Centre of mass, mass, count, inertia tensor about the centre and R_eq of the particles a
/// with selected(a).
template <int D>
struct Moments {
  typename Particles<D>::Vec com = Particles<D>::Vec::Zero();
  double mass = 0;
  std::size_t count = 0;
  typename Particles<D>::Mat I = Particles<D>::Mat::Zero();  // sum m (x - c)(x - c)^T
  double radius = 0;  // sqrt(2 <r^2>) (2-D), sqrt(5/3 <r^2>) (3-D), <r^2> mass-weighted
  double deformation() const { return (I(1, 1) - I(0, 0)) / (I(1, 1) + I(0, 0)); }
  /// a/b = sqrt(lambda_max / lambda_min) of I (0 when degenerate).
  double aspect_ratio() const {
    Eigen::SelfAdjointEigenSolver<typename Particles<D>::Mat> eig(I);
    const auto ev = eig.eigenvalues();
    return ev.minCoeff() > 0 ? std::sqrt(ev.maxCoeff() / ev.minCoeff()) : 0.0;
  }
};

template <int D, class Selected>
Moments<D> moments_of(const Particles<D>& p, Selected selected) {
  Moments<D> mo;
  for (std::size_t a = 0; a < p.size(); ++a)
    if (selected(a)) {
      mo.com += p.m[a] * p.x[a];
      mo.mass += p.m[a];
      ++mo.count;
    }
  if (mo.mass <= 0) return mo;
  mo.com /= mo.mass;
  double r2 = 0;
  for (std::size_t a = 0; a < p.size(); ++a) {
    if (!selected(a)) continue;
    const typename Particles<D>::Vec rel = p.x[a] - mo.com;
    mo.I.noalias() += p.m[a] * rel * rel.transpose();
    r2 += p.m[a] * rel.squaredNorm();
  }
  mo.radius = std::sqrt((D == 2 ? 2.0 : 5.0 / 3.0) * (r2 / mo.mass));
  return mo;
}

}  // namespace

template <int D>
Diagnostics measure(const Simulation<D>& sim) {
  const auto& p = sim.particles();
  const auto [heat_capacity, attraction] = std::visit(
      [](const auto& eos) { return std::pair{eos.heat_capacity(), eos.attraction()}; }, sim.eos());
  const std::size_t n = p.size();
  Diagnostics d;
  d.step = sim.step_count();
  d.time = sim.time();
  using Vec = typename Particles<D>::Vec;
  Vec momentum = Vec::Zero();
  d.t_min = d.h_min = 1e308;
  d.t_max = d.h_max = d.rho_max = -1e308;
  for (std::size_t a = 0; a < n; ++a) {
    const double m = p.m[a];
    d.e_kinetic += 0.5 * m * p.v[a].squaredNorm();
    d.e_thermal += m * heat_capacity * p.T[a];
    d.e_cohesive -= attraction * m * p.rho_bar[a];
    d.e_total += m * (0.5 * p.v[a].squaredNorm() + p.U[a]);
    momentum += m * p.v[a];
    d.t_mean += p.T[a];
    d.t_min = std::min(d.t_min, p.T[a]);
    d.t_max = std::max(d.t_max, p.T[a]);
    d.rho_mean += p.rho[a];
    d.rho_max = std::max(d.rho_max, p.rho[a]);
    d.h_mean += p.h[a];
    d.h_min = std::min(d.h_min, p.h[a]);
    d.h_max = std::max(d.h_max, p.h[a]);
  }
  d.t_mean /= n;
  d.rho_mean /= n;
  d.h_mean /= n;
  const Moments<D> all = moments_of(p, [](std::size_t) { return true; });
  d.radius = all.radius;
  for (int i = 0; i < D; ++i) {
    d.momentum[i] = momentum[i];
    d.com[i] = all.com[i];
    for (int j = 0; j < D; ++j) d.inertia[3 * i + j] = all.I(i, j);
  }
  d.aspect_ratio = all.aspect_ratio();
  d.deformation = all.deformation();
  const double ixx = all.I(0, 0), iyy = all.I(1, 1), ixy = all.I(0, 1);
  d.anisotropy = std::sqrt((ixx - iyy) * (ixx - iyy) + 4 * ixy * ixy) / (ixx + iyy);

  const double cut = liquid_density_cut(p.rho, d.rho_max);
  const Moments<D> liquid = moments_of(p, [&](std::size_t a) { return p.rho[a] > cut; });
  d.liquid_fraction = static_cast<double>(liquid.count) / static_cast<double>(n);
  if (liquid.mass > 0) {
    for (int i = 0; i < D; ++i) d.com_liquid[i] = liquid.com[i];
    d.aspect_ratio_liquid = liquid.aspect_ratio();
    d.radius_liquid = liquid.radius;
    d.deformation_liquid = liquid.deformation();
  }
  return d;
}

template <int D>
DropMoments drop_moments(const Particles<D>& p, const Diagnostics& d) {
  typename Particles<D>::Vec centre;
  for (int i = 0; i < D; ++i) centre[i] = d.com_liquid[i];
  const double reach2 = 4 * d.radius_liquid * d.radius_liquid;
  const Moments<D> drop =
      moments_of(p, [&](std::size_t a) { return (p.x[a] - centre).squaredNorm() < reach2; });
  DropMoments out;
  out.mass = drop.mass;
  out.particles = drop.count;
  out.radius = drop.radius;
  for (int i = 0; i < D; ++i) out.com[i] = drop.com[i];
  return out;
}

const std::vector<EnergyTerm>& energy_terms() {
  static const std::vector<EnergyTerm> terms = {
      {"e_kinetic", "sum m |v|^2 / 2", &Diagnostics::e_kinetic},
      {"e_thermal", "sum m (dof/2) k_B T", &Diagnostics::e_thermal},
      {"e_cohesive", "-a sum m rho_bar (rho_bar: density with the cohesive kernel H = c h)",
       &Diagnostics::e_cohesive},
      {"e_total", "e_kinetic + e_thermal + e_cohesive = sum m (|v|^2/2 + U)",
       &Diagnostics::e_total}};
  return terms;
}

nlohmann::json energies_json(const Diagnostics& d) {
  nlohmann::json j = nlohmann::json::object();
  for (const EnergyTerm& e : energy_terms()) j[e.name] = d.*e.value;
  return j;
}

namespace {

/// One energy.csv column: its name and value.
struct Column {
  std::string name;
  std::function<double(const Diagnostics&)> value;
};

const std::vector<Column>& columns() {
  static const std::vector<Column> table = [] {
    using D = const Diagnostics&;
    std::vector<Column> c = {{"step", [](D d) { return static_cast<double>(d.step); }},
                             {"time", [](D d) { return d.time; }}};
    for (const EnergyTerm& e : energy_terms()) {
      const auto member = e.value;
      c.push_back({e.name, [member](D d) { return d.*member; }});
    }
    const char* axes = "xyz";
    for (int i = 0; i < 3; ++i)
      c.push_back({std::string("momentum_") + axes[i], [i](D d) { return d.momentum[i]; }});
    for (int i = 0; i < 3; ++i)
      c.push_back({std::string("com_") + axes[i], [i](D d) { return d.com[i]; }});
    for (const auto& [name, member] :
         std::vector<std::pair<const char*, double Diagnostics::*>>{
             {"aspect_ratio", &Diagnostics::aspect_ratio},
             {"deformation", &Diagnostics::deformation},
             {"anisotropy", &Diagnostics::anisotropy},
             {"liquid_fraction", &Diagnostics::liquid_fraction},
             {"aspect_ratio_liquid", &Diagnostics::aspect_ratio_liquid},
             {"deformation_liquid", &Diagnostics::deformation_liquid},
             {"radius_liquid", &Diagnostics::radius_liquid},
             {"radius", &Diagnostics::radius},
             {"t_mean", &Diagnostics::t_mean},
             {"t_min", &Diagnostics::t_min},
             {"t_max", &Diagnostics::t_max},
             {"rho_mean", &Diagnostics::rho_mean},
             {"rho_max", &Diagnostics::rho_max},
             {"h_min", &Diagnostics::h_min},
             {"h_max", &Diagnostics::h_max},
             {"h_mean", &Diagnostics::h_mean}}) {
      const auto m = member;
      c.push_back({name, [m](D d) { return d.*m; }});
    }
    return c;
  }();
  return table;
}

}  // namespace

const std::vector<std::string>& diagnostic_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Column& c : columns()) n.push_back(c.name);
    return n;
  }();
  return names;
}

std::vector<double> diagnostic_values(const Diagnostics& d) {
  std::vector<double> v;
  v.reserve(columns().size());
  for (const Column& c : columns()) v.push_back(c.value(d));
  return v;
}

template Diagnostics measure<2>(const Simulation<2>&);
template Diagnostics measure<3>(const Simulation<3>&);
template DropMoments drop_moments<2>(const Particles<2>&, const Diagnostics&);
template DropMoments drop_moments<3>(const Particles<3>&, const Diagnostics&);

}  // namespace sphdrop
