// The lane passes (core/lane_pair_pass.h) against the scalar neighbour pass (core/pair_loop.h)
// on a jittered cloud with unequal smoothing lengths and masses: the same sums to round-off,
// the same recorded pairs, dW/dh and marks to the bit (grad_h's passes as well), and results
// that do not depend on the listed pairs beyond the range (lists built with different skins),
// in 2-D and 3-D, for each kernel, on one and two threads. (The lane primitives: test_lanes.cpp.)
#include "core/kernels/kernels.h"
#include "core/lane_pair_pass.h"
#include "core/physics/cohesion.h"
#include "core/physics/grad_h.h"
#include "core/physics/pilot_density.h"
#include "core/physics/summation_density.h"

#include <catch2/catch.hpp>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <random>
#include <vector>

using namespace sphdrop;

namespace {

template <int D>
struct Cloud {
  using Vec = Eigen::Matrix<double, D, 1>;
  std::vector<Vec> x, v;
  std::vector<double> h, m;
};

/// A lattice of `side`^D at spacing 0.75, jittered, with h in [1.9, 2.5] (a few particles
/// twice that) and m in [0.8, 1.2]; its particles in lattice order, as the engine keeps them.
template <int D>
Cloud<D> jittered_lattice(int side, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2), hs(1.9, 2.5), ms(0.8, 1.2),
      vs(-1.0, 1.0);
  Cloud<D> c;
  const int n = D == 2 ? side * side : side * side * side;
  for (int i = 0; i < n; ++i) {
    typename Cloud<D>::Vec x, v;
    int rest = i;
    for (int d = 0; d < D; ++d, rest /= side) {
      x[d] = 0.75 * (rest % side) + jitter(rng);
      v[d] = vs(rng);
    }
    c.x.push_back(x);
    c.v.push_back(v);
    c.h.push_back(i % 97 == 5 ? 2.0 * hs(rng) : hs(rng));
    c.m.push_back(ms(rng));
  }
  return c;
}

struct Result {
  std::vector<double> sums;  // per particle, the Out's fields
  std::vector<ListedPair> pairs;
  std::vector<double> dWdh;  // of the pairs, when recorded
  std::vector<std::uint64_t> marks;
  PassCounts counts;
  std::size_t listed = 0;  // pairs in the neighbour list
};

template <class T>
std::vector<T> joined(const std::vector<PerThread<RecordVector<T>>>& lists) {
  std::vector<T> all;
  for (const auto& t : lists) all.insert(all.end(), t.value.begin(), t.value.end());
  return all;
}

/// The pairs of recorded chunks: the lanes with F != 0 (F(r < h0) is never 0 for these kernels).
std::vector<ListedPair> pairs_of(const std::vector<ListedChunk>& chunks) {
  std::vector<ListedPair> pairs;
  for (const ListedChunk& c : chunks) {
    bool any = false;
    for (std::uint32_t i = 0; i < 4; ++i) {
      if (c.factor[i] == 0.0) continue;
      pairs.push_back({c.a, c.b0 + i, c.factor[i]});
      any = true;
    }
    if (!any) pairs.push_back({c.a, c.b0, -1.0});  // a chunk without pairs: never recorded
  }
  return pairs;
}


template <int D>
using Out = PassOutputs<SmoothedDensitySum, CohesiveDensitySum, Rates<D>>;

template <class Kernel, int D>
Result density_pass(const Cloud<D>& c, double skin, bool lanes, bool marks, int threads) {
  const double h0 = 2.25;
  const CohesiveRange range{2.0, 0.0};
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);  // before the build: the list's write windows are for them
  NeighborList<D> list;
  list.build(c.x, c.h, h0, range.c, skin, h0);
  const PairGeometry<D> geo{c.x, c.h, h0, range, c.m};
  const SummationDensity<D> density{c.m.data()};
  const CohesiveDensity<D> cohesive_density{c.m.data()};
  const CohesiveForce<D> cohesion{2.0, c.v.data()};
  constexpr std::size_t width = sizeof(Out<D>) / sizeof(double);
  Result r;
  r.sums.resize(c.x.size() * width);
  auto keep = [&](std::size_t a, const Out<D>& s) {
    std::memcpy(&r.sums[a * width], &s, sizeof(s));
  };
  PairAccumulator acc;
  PairLists pairs;
  PairMarks words;
  if (lanes && marks)
    r.counts = lane_neighbor_pass<Kernel, Out<D>>(acc, list, geo, PairMarkRecord{&words}, keep,
                                                  cohesive_density, cohesion, density);
  else if (lanes)
    r.counts = lane_neighbor_pass<Kernel, Out<D>>(acc, list, geo, PairRecord{&pairs}, keep,
                                                  cohesive_density, cohesion, density);
  else if (marks)
    r.counts = neighbor_pass<Kernel, Out<D>>(acc, list, geo, PairMarkRecord{&words}, keep,
                                             cohesive_density, cohesion, density);
  else
    r.counts = neighbor_pass<Kernel, Out<D>>(acc, list, geo, PairRecord{&pairs}, keep,
                                             cohesive_density, cohesion, density);
  omp_set_num_threads(before);
  r.pairs = joined(pairs);
  r.marks = joined(words);
  r.listed = list.pair_count();
  return r;
}

/// grad_h's density pass: the cohesive range's sensitivity (dW/dH) besides, dW/dh recorded.
template <int D>
Result grad_h_density_pass(const Cloud<D>& c, bool lanes, int threads) {
  using Kernel = LucyKernel<D>;
  using GradHOut = PaddedPassOutputs<SmoothedDensitySum, CohesiveDensitySum, Rates<D>,
                                     CohesiveRangeSensitivitySum>;
  const double h0 = 2.25;
  const CohesiveRange range{2.0, 0.0};
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  NeighborList<D> list;
  list.build(c.x, c.h, h0, range.c, 0.3, h0);
  const PairGeometry<D> geo{c.x, c.h, h0, range, c.m};
  std::vector<double> h_dot(c.x.size());
  for (std::size_t a = 0; a < h_dot.size(); ++a) h_dot[a] = 0.01 * c.v[a][0];
  const SummationDensity<D> density{c.m.data()};
  const CohesiveDensity<D> cohesive_density{c.m.data()};
  const CohesiveForce<D> cohesion{2.0, c.v.data()};
  std::vector<double> work_weight(c.x.size());
  for (std::size_t a = 0; a < h_dot.size(); ++a)
    work_weight[a] = CohesiveRangeWork<D>::weight(2.0, range.c, c.m[a], h_dot[a]);
  const CohesiveRangeSensitivity<D> sensitivity;
  const CohesiveRangeWork<D> range_work{work_weight.data()};
  constexpr std::size_t width = 2 + D + 1 + 1;
  Result r;
  r.sums.resize(c.x.size() * width);
  auto keep = [&](std::size_t a, const auto& s) {  // the lane pass gives it without padding
    std::memcpy(&r.sums[a * width], &s, width * sizeof(double));
  };
  PairAccumulator acc;
  PairLists pairs;
  ScalarLists dwdh;
  const PairRecord record{&pairs, &dwdh};
  if (lanes)
    r.counts = lane_neighbor_pass<Kernel, GradHOut>(acc, list, geo, record, keep,
                                                    cohesive_density, cohesion, density,
                                                    sensitivity, range_work);
  else
    r.counts = neighbor_pass<Kernel, GradHOut>(acc, list, geo, record, keep, cohesive_density,
                                               cohesion, density, sensitivity, range_work);
  omp_set_num_threads(before);
  r.pairs = joined(pairs);
  r.dWdh = joined(dwdh);
  return r;
}

/// grad_h's pilot pass: d rho_hat/dt besides, the pairs within h0 recorded with F.
template <int D>
Result grad_h_pilot_pass(const Cloud<D>& c, bool lanes) {
  using Kernel = LucyKernel<D>;
  using PilotOut = PassOutputs<PilotDensitySum, PilotDensityRateSum>;
  const double h0 = 2.25;
  NeighborList<D> list;
  list.build(c.x, c.h, h0, 2.0, 0.3, h0);
  const PairGeometry<D> geo{c.x, c.h, h0, CohesiveRange{2.0, 0.0}, c.m};
  const PilotDensity<D> pilot{c.m.data()};
  const PilotDensityRate<D> rate{c.v.data()};
  Result r;
  r.sums.resize(2 * c.x.size());
  auto keep = [&](std::size_t a, const PilotOut& s) { std::memcpy(&r.sums[2 * a], &s, sizeof(s)); };
  PairAccumulator acc;
  if (lanes) {
    ChunkLists chunks;
    lane_pilot_pass<Kernel, PilotOut>(acc, list, geo, &chunks, keep, pilot, rate);
    r.pairs = pairs_of(joined(chunks));
  } else {
    PairLists pairs;
    neighbor_pass<Kernel, PilotOut>(acc, list, geo, PairRecord{&pairs}, keep, pilot, rate);
    r.pairs = joined(pairs);
  }
  return r;
}

/// grad_h's force over the pilot pairs: recorded as pairs by the scalar pilot pass and passed
/// over one at a time, or recorded as chunks by the lane pilot pass and passed over four at a
/// time. The force on each particle, D values each.
template <int D>
std::vector<double> grad_h_force(const Cloud<D>& c, bool lanes, int threads) {
  using Kernel = LucyKernel<D>;
  using PilotOut = PassOutputs<PilotDensitySum>;
  const double h0 = 2.25;
  NeighborList<D> list;
  list.build(c.x, c.h, h0, 2.0, 0.3, h0);
  const PairGeometry<D> geo{c.x, c.h, h0, CohesiveRange{2.0, 0.0}, c.m};
  const PilotDensity<D> pilot{c.m.data()};
  std::vector<double> psi(c.x.size());
  for (std::size_t a = 0; a < psi.size(); ++a) psi[a] = std::sin(0.37 * a) * c.m[a];
  const GradHForce<D> force{psi.data()};
  std::vector<double> out(D * c.x.size());
  auto keep = [&](std::size_t a, const GradHForceSum<D>& s) {
    std::memcpy(&out[D * a], &s, sizeof(s));
  };
  auto ignore = [](std::size_t, const PilotOut&) {};
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  PairAccumulator acc;
  using Out = PassOutputs<GradHForceSum<D>>;
  if (lanes) {
    ChunkLists chunks;
    lane_pilot_pass<Kernel, PilotOut>(acc, list, geo, &chunks, ignore, pilot);
    LaneArrays<D> copies;
    copies.set_positions_and_masses(c.x, c.m);
    lane_listed_chunk_pass<Out>(acc, chunks, copies, keep, force);
  } else {
    PairLists pairs;
    neighbor_pass<Kernel, PilotOut>(acc, list, geo, PairRecord{&pairs}, ignore, pilot);
    listed_pair_pass<PairRange::Pilot, Out>(acc, ListedPairs{pairs}, c.x, c.m, keep, force);
  }
  omp_set_num_threads(before);
  return out;
}

template <class Kernel, int D>
std::vector<double> pilot_pass(const Cloud<D>& c, double skin, bool lanes, bool near) {
  const double h0 = 2.25;
  NeighborList<D> list;
  list.build(c.x, c.h, h0, 2.0, skin, near ? h0 : 0.0);
  const PairGeometry<D> geo{c.x, c.h, h0, CohesiveRange{2.0, 0.0}, c.m};
  const PilotDensity<D> pilot{c.m.data()};
  std::vector<double> rho(c.x.size());
  auto keep = [&](std::size_t a, const PilotDensitySum& s) { rho[a] = s.rho_hat; };
  PairAccumulator acc;
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);  // the same thread shares whatever the list
  if (lanes)
    lane_pilot_pass<Kernel, PassOutputs<PilotDensitySum>>(acc, list, geo, nullptr, keep, pilot);
  else
    neighbor_pass<Kernel, PassOutputs<PilotDensitySum>>(acc, list, geo, PairRecord{}, keep,
                                                        pilot);
  omp_set_num_threads(before);
  return rho;
}

bool same_pairs(const std::vector<ListedPair>& a, const std::vector<ListedPair>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].a != b[k].a || a[k].b != b[k].b ||
        std::memcmp(&a[k].factor, &b[k].factor, sizeof(double)) != 0)
      return false;
  return true;
}

/// The largest |x - y| / scale over the fields, scale the field's largest |y|.
double worst_relative_difference(const std::vector<double>& x, const std::vector<double>& y,
                                 std::size_t width) {
  double worst = 0.0;
  for (std::size_t w = 0; w < width; ++w) {
    double scale = 0.0;
    for (std::size_t a = w; a < y.size(); a += width) scale = std::max(scale, std::abs(y[a]));
    for (std::size_t a = w; a < y.size(); a += width)
      worst = std::max(worst, std::abs(x[a] - y[a]) / scale);
  }
  return worst;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("the lane density pass gives the scalar pass's sums, pairs and marks",
                       "[pair_loop][lanes]", ((class Kernel, int D), Kernel, D),
                       (LucyKernel<2>, 2), (WendlandC2Kernel<2>, 2), (LucyKernel<3>, 3),
                       (WendlandC2Kernel<3>, 3)) {
  const Cloud<D> cloud = jittered_lattice<D>(D == 2 ? 24 : 9, 7);
  constexpr std::size_t width = sizeof(Out<D>) / sizeof(double);
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    const Result scalar = density_pass<Kernel, D>(cloud, 0.3, false, false, threads);
    const Result lanes = density_pass<Kernel, D>(cloud, 0.3, true, false, threads);
    // the pass saw pairs: every particle has some within h_ab and many within H_ab
    REQUIRE(scalar.counts.pairs_recorded > 4 * cloud.x.size());
    CHECK(lanes.counts.pairs_in_range == scalar.counts.pairs_in_range);
    CHECK(lanes.counts.pairs_recorded == scalar.counts.pairs_recorded);
    CHECK(same_pairs(lanes.pairs, scalar.pairs));
    // a's sums are added in another order: round-off, not more
    const double worst = worst_relative_difference(lanes.sums, scalar.sums, width);
    CHECK(worst < 1e-13);
    CHECK(worst > 0.0);  // else the comparison would not show that the lane pass ran
    const Result scalar_marks = density_pass<Kernel, D>(cloud, 0.3, false, true, threads);
    const Result lane_marks = density_pass<Kernel, D>(cloud, 0.3, true, true, threads);
    CHECK(lane_marks.marks == scalar_marks.marks);
    CHECK(lane_marks.sums == lanes.sums);
  }
}

TEMPLATE_TEST_CASE_SIG("the lane passes read the same from the caller's padded copies as from "
                       "the particle arrays", "[pair_loop][lanes]", ((int D), D), 2, 3) {
  // n = 529 or 729, not a multiple of 4: the last chunk's lanes reach the padding
  const Cloud<D> cloud = jittered_lattice<D>(D == 2 ? 23 : 9, 5);
  REQUIRE(cloud.x.size() % 4 == 1);
  LaneArrays<D> copies;
  copies.set_positions_and_masses(cloud.x, cloud.m);
  copies.set_smoothing_lengths(cloud.h);
  const std::size_t n = cloud.x.size();
  for (std::size_t a = n; a < n + 4; ++a) {  // the padding repeats the last particle
    CHECK(copies.h[a] == cloud.h[n - 1]);
    CHECK(copies.m[a] == cloud.m[n - 1]);
    for (int d = 0; d < D; ++d) CHECK(copies.x[d][a] == cloud.x[n - 1][d]);
  }
  const double h0 = 2.25;
  const CohesiveRange range{2.0, 0.0};
  NeighborList<D> list;
  list.build(cloud.x, cloud.h, h0, range.c, 0.3, h0);
  const SummationDensity<D> density{cloud.m.data()};
  const CohesiveDensity<D> cohesive_density{cloud.m.data()};
  const CohesiveForce<D> cohesion{2.0, cloud.v.data()};
  const PilotDensity<D> pilot{cloud.m.data()};
  constexpr std::size_t width = sizeof(Out<D>) / sizeof(double);
  auto run = [&](const LaneArrays<D>* lanes) {
    const PairGeometry<D> geo{cloud.x, cloud.h, h0, range, cloud.m, lanes};
    std::vector<double> sums(n * width), rho_hat(n);
    PairAccumulator acc;
    PairLists pairs;
    lane_neighbor_pass<LucyKernel<D>, Out<D>>(
        acc, list, geo, PairRecord{&pairs},
        [&](std::size_t a, const Out<D>& s) { std::memcpy(&sums[a * width], &s, sizeof(s)); },
        cohesive_density, cohesion, density);
    lane_pilot_pass<LucyKernel<D>, PassOutputs<PilotDensitySum>>(
        acc, list, geo, nullptr,
        [&](std::size_t a, const PilotDensitySum& s) { rho_hat[a] = s.rho_hat; }, pilot);
    return std::make_pair(sums, rho_hat);
  };
  const auto own = run(nullptr), given = run(&copies);
  REQUIRE(*std::max_element(own.second.begin(), own.second.end()) > 0.0);
  CHECK(given.first == own.first);  // bit for bit
  CHECK(given.second == own.second);
  // copies of other particles, or without h for the density pass, are refused, not read
  const Cloud<D> other = jittered_lattice<D>(D == 2 ? 22 : 8, 5);
  LaneArrays<D> wrong;
  wrong.set_positions_and_masses(other.x, other.m);
  wrong.set_smoothing_lengths(other.h);
  CHECK_THROWS_AS(run(&wrong), std::logic_error);
  LaneArrays<D> without_h;
  without_h.set_positions_and_masses(cloud.x, cloud.m);
  CHECK_THROWS_AS(run(&without_h), std::logic_error);
  // a pass over recorded chunks refuses copies without positions and masses
  const std::vector<double> psi(n, 1.0);
  const GradHForce<D> force{psi.data()};
  PairAccumulator acc;
  ChunkLists chunks;
  auto ignore = [](std::size_t, const GradHForceSum<D>&) {};
  CHECK_THROWS_AS(
      lane_listed_chunk_pass<PassOutputs<GradHForceSum<D>>>(acc, chunks, LaneArrays<D>{}, ignore,
                                                            force),
      std::logic_error);
}

TEMPLATE_TEST_CASE_SIG("the lane passes do not depend on the listed pairs beyond the range",
                       "[pair_loop][lanes]", ((int D), D), 2, 3) {
  // a longer skin lists more pairs beyond the range, which cuts the runs of consecutive
  // neighbours into other chunks; a's sums must not see it (one thread: the same first
  // particles for the thread whatever the list)
  const Cloud<D> cloud = jittered_lattice<D>(D == 2 ? 24 : 9, 11);
  const Result short_skin = density_pass<LucyKernel<D>, D>(cloud, 0.1, true, false, 1);
  const Result long_skin = density_pass<LucyKernel<D>, D>(cloud, 0.9, true, false, 1);
  REQUIRE(long_skin.counts.pairs_in_range == short_skin.counts.pairs_in_range);
  REQUIRE(long_skin.listed > short_skin.listed + short_skin.listed / 10);
  CHECK(long_skin.sums == short_skin.sums);
  CHECK(same_pairs(long_skin.pairs, short_skin.pairs));
  CHECK(pilot_pass<LucyKernel<D>, D>(cloud, 0.1, true, true) ==
        pilot_pass<LucyKernel<D>, D>(cloud, 0.9, true, false));
}

TEMPLATE_TEST_CASE_SIG("the lane pilot pass gives the scalar pass's pilot densities",
                       "[pair_loop][lanes]", ((int D), D), 2, 3) {
  const Cloud<D> cloud = jittered_lattice<D>(D == 2 ? 24 : 9, 13);
  for (bool near : {true, false}) {
    CAPTURE(near);
    const std::vector<double> scalar = pilot_pass<LucyKernel<D>, D>(cloud, 0.3, false, near);
    const std::vector<double> lanes = pilot_pass<LucyKernel<D>, D>(cloud, 0.3, true, near);
    REQUIRE(*std::min_element(scalar.begin(), scalar.end()) > 0.0);
    CHECK(worst_relative_difference(lanes, scalar, 1) < 1e-14);
  }
}

TEMPLATE_TEST_CASE_SIG("grad_h's lane passes give the scalar passes' sums and records",
                       "[pair_loop][lanes]", ((int D), D), 2, 3) {
  const Cloud<D> cloud = jittered_lattice<D>(D == 2 ? 24 : 9, 17);
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    const Result scalar = grad_h_density_pass<D>(cloud, false, threads);
    const Result lanes = grad_h_density_pass<D>(cloud, true, threads);
    REQUIRE(scalar.dWdh.size() == scalar.pairs.size());
    REQUIRE(scalar.pairs.size() > 4 * cloud.x.size());
    CHECK(same_pairs(lanes.pairs, scalar.pairs));
    CHECK(lanes.dWdh == scalar.dWdh);
    CHECK(worst_relative_difference(lanes.sums, scalar.sums, 2 + D + 1 + 2) < 1e-12);
  }
  const Result scalar = grad_h_pilot_pass<D>(cloud, false);
  const Result lanes = grad_h_pilot_pass<D>(cloud, true);
  REQUIRE(scalar.pairs.size() > 2 * cloud.x.size());
  CHECK(same_pairs(lanes.pairs, scalar.pairs));
  CHECK(worst_relative_difference(lanes.sums, scalar.sums, 2) < 1e-12);
}

TEMPLATE_TEST_CASE_SIG("grad_h's force over the recorded chunks is the force over the pairs",
                       "[pair_loop][lanes]", ((int D), D), 2, 3) {
  const Cloud<D> cloud = jittered_lattice<D>(D == 2 ? 24 : 9, 23);
  const std::vector<double> scalar = grad_h_force<D>(cloud, false, 1);
  double largest = 0.0;
  for (double f : scalar) largest = std::max(largest, std::abs(f));
  REQUIRE(largest > 1e-3);
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    const std::vector<double> lanes = grad_h_force<D>(cloud, true, threads);
    REQUIRE(lanes.size() == scalar.size());
    double worst = 0.0;  // relative to the largest: a force's components can cancel
    for (std::size_t k = 0; k < lanes.size(); ++k)
      worst = std::max(worst, std::abs(lanes[k] - scalar[k]) / largest);
    CHECK(worst < 1e-13);
  }
}

/// The pilot pass's pairs passed over twice, as pairs (by particle) and as chunks (by field),
/// in two passes or in one region (WithFieldPass): each particle's two forces, D values each,
/// and whether every particle's pair finish ran before its chunk finish.
template <int D>
std::pair<std::vector<double>, bool> pairs_and_chunks(const Cloud<D>& c, bool one_region,
                                                      int threads) {
  using Kernel = LucyKernel<D>;
  using PilotOut = PassOutputs<PilotDensitySum>;
  using Out = PassOutputs<GradHForceSum<D>>;
  const double h0 = 2.25;
  NeighborList<D> list;
  list.build(c.x, c.h, h0, 2.0, 0.3, h0);
  const PairGeometry<D> geo{c.x, c.h, h0, CohesiveRange{2.0, 0.0}, c.m};
  const PilotDensity<D> pilot{c.m.data()};
  std::vector<double> psi(c.x.size()), other(c.x.size());
  for (std::size_t a = 0; a < psi.size(); ++a) {
    psi[a] = std::sin(0.37 * a) * c.m[a];
    other[a] = std::cos(0.23 * a);
  }
  const GradHForce<D> force{psi.data()}, other_force{other.data()};
  const std::size_t n = c.x.size();
  std::vector<double> out(2 * D * n);
  std::vector<int> pair_finished(n, 0);
  bool in_order = true;
  auto keep_pairs = [&](std::size_t a, const GradHForceSum<D>& s) {
    std::memcpy(&out[2 * D * a], &s, sizeof(s));
    pair_finished[a] = 1;
  };
  auto keep_chunks = [&](std::size_t a, const GradHForceSum<D>& s) {
    std::memcpy(&out[2 * D * a + D], &s, sizeof(s));
    if (one_region && !pair_finished[a]) in_order = false;
  };
  auto ignore = [](std::size_t, const PilotOut&) {};
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  PairAccumulator acc;
  ChunkLists chunks;
  lane_pilot_pass<Kernel, PilotOut>(acc, list, geo, &chunks, ignore, pilot);
  PairLists pairs;
  neighbor_pass<Kernel, PilotOut>(acc, list, geo, PairRecord{&pairs}, ignore, pilot);
  LaneArrays<D> copies;
  copies.set_positions_and_masses(c.x, c.m);
  if (one_region) {
    auto body = detail::listed_chunk_body<Out, D>(chunks, copies, other_force);
    WithFieldPass<Out, decltype(body), decltype(keep_chunks)> both{acc, body, keep_chunks};
    listed_pair_pass<PairRange::Pilot, Out>(both, ListedPairs{pairs}, c.x, c.m, keep_pairs,
                                            force);
  } else {
    listed_pair_pass<PairRange::Pilot, Out>(acc, ListedPairs{pairs}, c.x, c.m, keep_pairs,
                                            force);
    lane_listed_chunk_pass<Out>(acc, chunks, copies, keep_chunks, other_force);
  }
  omp_set_num_threads(before);
  return {out, in_order};
}

TEMPLATE_TEST_CASE_SIG("a pass by particle and one by field in one region give the two passes' "
                       "sums, the first finish first", "[pair_loop][lanes]", ((int D), D), 2, 3) {
  const Cloud<D> cloud = jittered_lattice<D>(D == 2 ? 24 : 9, 29);
  for (int threads : {1, 2}) {
    CAPTURE(threads);
    const auto apart = pairs_and_chunks<D>(cloud, false, threads);
    const auto together = pairs_and_chunks<D>(cloud, true, threads);
    double largest = 0.0;
    for (double f : apart.first) largest = std::max(largest, std::abs(f));
    REQUIRE(largest > 1e-3);
    CHECK(together.first == apart.first);  // bit for bit
    CHECK(together.second);
  }
}

TEST_CASE("lanes: the loads at the end of the arrays read nothing past them", "[lanes]") {
  // four lanes from b0 = n - 2: the last two read particle n - 1
  const std::vector<double> h{1.0, 2.0, 3.0, 4.0, 5.0};
  const Lanes tail = detail::load_lanes(h.data(), 3, h.size());
  CHECK((tail[0] == 4.0 && tail[1] == 5.0 && tail[2] == 5.0 && tail[3] == 5.0));
  const std::vector<double> xy{0, 1, 10, 11, 20, 21, 30, 31, 40, 41};  // five 2-D points
  Lanes c[2];
  detail::load_lanes<2>(xy.data(), 1, 5, c);
  CHECK((c[0][0] == 10 && c[0][3] == 40 && c[1][0] == 11 && c[1][3] == 41));
  detail::load_lanes<2>(xy.data(), 3, 5, c);
  CHECK((c[0][0] == 30 && c[0][1] == 40 && c[0][3] == 40 && c[1][2] == 41));
  const std::vector<double> xyz{0, 1, 2, 10, 11, 12, 20, 21, 22, 30, 31, 32, 40, 41, 42};
  Lanes d[3];
  detail::load_lanes<3>(xyz.data(), 1, 5, d);
  CHECK((d[0][0] == 10 && d[1][1] == 21 && d[2][3] == 42));
  detail::load_lanes<3>(xyz.data(), 2, 5, d);
  CHECK((d[0][0] == 20 && d[2][2] == 42 && d[2][3] == 42));
}
