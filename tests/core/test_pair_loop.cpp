// The pair-loop driver's storage choices change memory and time, never results: pairs within
// h_ab stored or only marked (kernel.pair_records), neighbour lists as indices or coded
// (kernel.neighbor_list), each combination giving the same state to the bit after a run of
// every model variant that has a pass of its own, in 2-D and 3-D, on one and two threads.
#include "core/pair_loop.h"
#include "core/simulation.h"
#include "physics/lattice_fixture.h"

#include <catch2/catch.hpp>

#include <omp.h>

#include <memory>

#include <string>
#include <vector>

using namespace sphdrop;
using namespace sphdrop::testing;

namespace {

struct Variant {
  std::string name;
  void (*apply)(PhysicsParams&);
};

const std::vector<Variant>& variants() {
  static const std::vector<Variant> all = {
      {"the paper's model", [](PhysicsParams&) {}},
      {"grad_h", [](PhysicsParams& p) { p.adke_grad_h = true; }},
      {"one_pass", [](PhysicsParams& p) { p.second_derivatives = SecondDerivatives::OnePass; }},
      {"one_pass with grad_h",
       [](PhysicsParams& p) {
         p.second_derivatives = SecondDerivatives::OnePass;
         p.adke_grad_h = true;
       }},
      {"a fixed cohesion length", [](PhysicsParams& p) { p.cohesion_length = 4.5; }},
      {"a fixed cohesion length with grad_h",
       [](PhysicsParams& p) {
         p.cohesion_length = 4.5;
         p.adke_grad_h = true;
       }},
  };
  return all;
}

template <int D>
Particles<D> run(PhysicsParams params, bool marked, bool coded, int threads, int steps) {
  params.marked_pair_records = marked;
  params.coded_neighbor_list = coded;
  params.dimension = D;
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  std::unique_ptr<Simulation<D>> sim;
  if constexpr (D == 2) {
    sim = paper_lattice<D>(params, 14);
  } else {  // the 3-D drop's lattice (examples/drop3d.json): at 0.75 it is beyond the EOS's limit
    InitialOptions lattice = lattice_options(7, 7, 7);
    lattice.spacing = 0.85;
    params.h0 = 3.0 * 0.85;
    sim = std::make_unique<Simulation<D>>(params, make_lattice<D>(lattice));
    sim->set_uniform_temperature(0.2);
  }
  for (int s = 0; s < steps; ++s) sim->step();
  omp_set_num_threads(before);
  return sim->particles();
}

template <int D>
void require_same_state(const Particles<D>& a, const Particles<D>& b) {
  REQUIRE(a.size() == b.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    differ += a.x[i] != b.x[i] || a.v[i] != b.v[i] || a.U[i] != b.U[i] || a.h[i] != b.h[i] ||
              a.acc[i] != b.acc[i] || a.dUdt[i] != b.dUdt[i];
  CHECK(differ == 0);
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("marked pair records and coded lists give the stored, indexed run's "
                       "state to the bit",
                       "[pair_loop][pair_records]", ((int D), D), 2, 3) {
  const int steps = D == 2 ? 60 : 15;
  for (const Variant& variant : variants()) {
    PhysicsParams params = paper_params(3.0, 0.9, 0.6);
    variant.apply(params);
    for (int threads : {1, 2}) {
      CAPTURE(variant.name, threads);
      const Particles<D> reference = run<D>(params, false, false, threads, steps);
      // the run moved: a comparison of unchanged states would prove nothing
      REQUIRE(reference.acc[0].norm() > 0.0);
      require_same_state(run<D>(params, true, false, threads, steps), reference);
      require_same_state(run<D>(params, true, true, threads, steps), reference);
    }
  }
}

TEST_CASE("marks count the pairs within h_ab that stored records hold", "[pair_loop][pair_records]") {
  PhysicsParams params = paper_params(3.0, 0.9, 0.6);
  params.marked_pair_records = false;
  auto stored = paper_lattice<2>(params, 14);
  params.marked_pair_records = true;
  auto marked = paper_lattice<2>(params, 14);
  stored->step();
  marked->step();
  // a 14 x 14 lattice at h0 = 2.25: each particle has some ten pairs within h_ab
  CHECK(stored->pairs_within_h() > 5 * 196);
  CHECK(stored->pairs_within_h() < 20 * 196);
  CHECK(marked->pairs_within_h() == stored->pairs_within_h());
}

TEST_CASE("a thread's scratch outside its write window is neither zeroed nor summed",
          "[pair_loop][windows]") {
  struct Sum {
    double value;
  };
  const std::size_t n = 1000;
  const int before = omp_get_max_threads();
  omp_set_num_threads(2);
  PairAccumulator acc;
  std::vector<double> result(n);
  auto keep = [&](std::size_t a, const Sum& s) { result[a] = s.value; };
  // a first pass writes 1e6 everywhere, leaving it in both threads' scratch
  acc.accumulate<Sum>(
      n, [&](int, int, Sum* out) { for (std::size_t a = 0; a < n; ++a) out[a].value = 1e6; },
      keep);
  REQUIRE(result[500] == 2e6);
  // then thread t adds t + 1 to the particles of its window only: thread 0 [0, 600), thread 1
  // [400, 1000); what the first pass left outside them must not be seen
  const std::size_t lo[2] = {0, 400}, end[2] = {600, 1000};
  acc.accumulate<Sum>(
      n,
      [&](int t, int nt, Sum* out) {
        REQUIRE(nt == 2);
        for (std::size_t a = lo[t]; a < end[t]; ++a) out[a].value += t + 1;
      },
      keep, WriteWindows{2, lo, end});
  CHECK(result[0] == 1.0);
  CHECK(result[399] == 1.0);
  CHECK(result[400] == 3.0);
  CHECK(result[599] == 3.0);
  CHECK(result[600] == 2.0);
  CHECK(result[999] == 2.0);
  // windows for another thread count are ignored: every thread's whole scratch is zeroed, summed
  acc.accumulate<Sum>(
      n, [&](int t, int, Sum* out) { out[10 * t].value += 5.0; }, keep, WriteWindows{3, lo, end});
  CHECK(result[0] == 5.0);
  CHECK(result[10] == 5.0);
  CHECK(result[700] == 0.0);
  omp_set_num_threads(before);
}
