// RightHandSide (core/right_hand_side.cpp): the closing half kick taken in the rates pass's
// parallel finish is the loop after the pass, bit for bit, on every path of stress_and_heat.
#include "core/right_hand_side.h"
#include "physics/lattice_fixture.h"

#include <catch2/catch.hpp>

#include <omp.h>

#include <cmath>
#include <vector>

using namespace sphdrop;
using namespace sphdrop::testing;

namespace {

/// The paper's lattice after a few steps (moving, with unequal temperatures), its state with
/// the rates of the next evaluation: the kick in the pass (`fused`) or after it.
template <int D>
Particles<D> kicked(const PhysicsParams& params, const Particles<D>& start, bool fused) {
  Particles<D> p = start;
  auto rhs = make_right_hand_side<D>(params);
  const ClosingKick kick{0.5 * params.dt};
  const std::vector<typename Particles<D>::Vec> v = p.v;  // a predictor's v and U
  const std::vector<double> U = p.U;
  rhs->densities(p, v, &U);
  rhs->stress_and_heat(p, v, fused ? &kick : nullptr);
  if (!fused) {
    for (std::size_t a = 0; a < p.size(); ++a) {
      p.v[a] += kick.half_dt * p.acc[a];
      p.U[a] += kick.half_dt * p.dUdt[a];
    }
    rhs->thermo(p, p.U);
  }
  return p;
}

}  // namespace

TEST_CASE("the closing kick in the rates pass is the kick after it, on every path",
          "[right_hand_side]") {
  const auto second = GENERATE(SecondDerivatives::TwoPass, SecondDerivatives::OnePass);
  const bool grad_h = GENERATE(false, true);
  const int threads = GENERATE(1, 2);
  PhysicsParams params = paper_params(3.0, 0.9, 0.6);
  params.second_derivatives = second;
  params.adke_grad_h = grad_h;
  auto sim = paper_lattice(params, 12);
  for (int s = 0; s < 20; ++s) sim->step();
  const Particles<2>& start = sim->particles();
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  const Particles<2> fused = kicked(params, start, true), after = kicked(params, start, false);
  omp_set_num_threads(before);
  double moved = 0.0;
  for (std::size_t a = 0; a < start.size(); ++a) moved += (fused.v[a] - start.v[a]).norm();
  REQUIRE(moved > 0.0);  // the kick did something
  CHECK(fused.v == after.v);
  CHECK(fused.U == after.U);
  CHECK(fused.T == after.T);
  CHECK(fused.p == after.p);
  CHECK(fused.acc == after.acc);
  CHECK(fused.dUdt == after.dUdt);
}
