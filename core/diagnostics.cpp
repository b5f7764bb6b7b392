#include "core/diagnostics.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <utility>

namespace sphdrop {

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
  using Mat = typename Particles<D>::Mat;
  Vec momentum = Vec::Zero(), com = Vec::Zero();
  double mass = 0;
  d.t_min = d.h_min = 1e308;
  d.t_max = d.h_max = d.rho_max = -1e308;
  for (std::size_t a = 0; a < n; ++a) {
    const double m = p.m[a];
    d.e_kinetic += 0.5 * m * p.v[a].squaredNorm();
    d.e_thermal += m * heat_capacity * p.T[a];
    d.e_cohesive -= attraction * m * p.rho_bar[a];
    d.e_total += m * (0.5 * p.v[a].squaredNorm() + p.U[a]);
    momentum += m * p.v[a];
    com += m * p.x[a];
    mass += m;
    d.t_mean += p.T[a];
    d.t_min = std::min(d.t_min, p.T[a]);
    d.t_max = std::max(d.t_max, p.T[a]);
    d.rho_mean += p.rho[a];
    d.rho_max = std::max(d.rho_max, p.rho[a]);
    d.h_mean += p.h[a];
    d.h_min = std::min(d.h_min, p.h[a]);
    d.h_max = std::max(d.h_max, p.h[a]);
  }
  com /= mass;
  d.t_mean /= n;
  d.rho_mean /= n;
  d.h_mean /= n;
  Mat I = Mat::Zero();
  double r2 = 0;
  for (std::size_t a = 0; a < n; ++a) {
    const Vec rel = p.x[a] - com;
    I.noalias() += p.m[a] * rel * rel.transpose();
    r2 += p.m[a] * rel.squaredNorm();
  }
  r2 /= mass;
  d.radius = std::sqrt((D == 2 ? 2.0 : 5.0 / 3.0) * r2);
  for (int i = 0; i < D; ++i) {
    d.momentum[i] = momentum[i];
    d.com[i] = com[i];
    for (int j = 0; j < D; ++j) d.inertia[3 * i + j] = I(i, j);
  }
  Eigen::SelfAdjointEigenSolver<Mat> eig(I);
  const auto ev = eig.eigenvalues();
  d.aspect_ratio = ev.minCoeff() > 0 ? std::sqrt(ev.maxCoeff() / ev.minCoeff()) : 0.0;
  const double ixx = I(0, 0), iyy = I(1, 1), ixy = I(0, 1);
  d.deformation = (iyy - ixx) / (iyy + ixx);
  d.anisotropy = std::sqrt((ixx - iyy) * (ixx - iyy) + 4 * ixy * ixy) / (ixx + iyy);
  return d;
}

const std::vector<std::string>& diagnostic_columns() {
  static const std::vector<std::string> cols = {
      "step",       "time",       "e_kinetic",  "e_thermal",    "e_cohesive",  "e_total",
      "momentum_x", "momentum_y", "momentum_z", "com_x",        "com_y",       "com_z",
      "aspect_ratio", "deformation", "anisotropy", "radius",    "t_mean",      "t_min",
      "t_max",      "rho_mean",   "rho_max",    "h_min",        "h_max",       "h_mean"};
  return cols;
}

std::vector<double> diagnostic_values(const Diagnostics& d) {
  return {static_cast<double>(d.step), d.time, d.e_kinetic, d.e_thermal, d.e_cohesive,
          d.e_total, d.momentum[0], d.momentum[1], d.momentum[2], d.com[0], d.com[1], d.com[2],
          d.aspect_ratio, d.deformation, d.anisotropy, d.radius, d.t_mean, d.t_min, d.t_max,
          d.rho_mean, d.rho_max, d.h_min, d.h_max, d.h_mean};
}

template Diagnostics measure<2>(const Simulation<2>&);
template Diagnostics measure<3>(const Simulation<3>&);

}  // namespace sphdrop
