// Structure-of-arrays particle storage for a D-dimensional run. Integrated variables (x, v, U),
// constants (m, id) and the quantities derived at every right-hand-side evaluation.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace sphdrop {

template <int D>
struct Particles {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;

  // state
  std::vector<Vec> x, v;
  std::vector<double> U;  // internal energy per unit mass
  std::vector<double> m;
  std::vector<std::int64_t> id;
  // rates (kept between steps by the kick-drift-kick integrator, hence checkpointed)
  std::vector<Vec> acc;
  std::vector<double> dUdt;
  // derived at each evaluation
  std::vector<double> rho_pilot, h, rho, rho_bar, T, p;
  std::vector<Mat> grad_v, stress_over_rho2;
  std::vector<Vec> heat_over_rho2;  // q/rho^2 with q = -kappa grad T

  std::size_t size() const { return x.size(); }

  void resize(std::size_t n) {
    x.resize(n, Vec::Zero());
    v.resize(n, Vec::Zero());
    U.resize(n, 0.0);
    m.resize(n, 1.0);
    id.resize(n, 0);
    acc.resize(n, Vec::Zero());
    dUdt.resize(n, 0.0);
    for (auto* a : {&rho_pilot, &h, &rho, &rho_bar, &T, &p}) a->resize(n, 0.0);
    grad_v.resize(n, Mat::Zero());
    stress_over_rho2.resize(n, Mat::Zero());
    heat_over_rho2.resize(n, Vec::Zero());
  }
};

}  // namespace sphdrop
