#include "core/neighbors/neighbor_list.h"

#include <catch2/catch.hpp>

#include <iterator>
#include <random>
#include <set>

using namespace sphdrop;

namespace {

template <int D>
struct Cloud {
  std::vector<Eigen::Matrix<double, D, 1>> x;
  std::vector<double> h;
};

template <int D>
Cloud<D> random_cloud(std::size_t n, double box, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-box, box), hs(0.8, 2.0);
  Cloud<D> c;
  c.x.resize(n);
  c.h.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < D; ++d) c.x[i][d] = pos(rng);
    c.h[i] = hs(rng);
  }
  return c;
}

// every test runs on both ways of storing the lists
template <int D>
using Storage = typename NeighborList<D>::Storage;
template <int D>
const Storage<D> storages[] = {Storage<D>::Indices, Storage<D>::Coded};

template <int D>
std::vector<std::vector<std::uint32_t>> as_lists(const NeighborList<D>& list, std::size_t n) {
  std::vector<std::vector<std::uint32_t>> out(n);
  for (std::size_t a = 0; a < n; ++a) out[a] = list.neighbor_vector(a);
  return out;
}

/// How many particles' near sub-lists are not their listed pairs within near + skin (1.5 + 0.3).
template <int D>
std::size_t wrong_near_lists(const NeighborList<D>& list, const Cloud<D>& c,
                             const std::vector<std::vector<std::uint32_t>>& brute) {
  std::size_t wrong = 0;
  for (std::size_t a = 0; a < c.x.size(); ++a) {
    std::vector<std::uint32_t> near;
    for (std::uint32_t b : brute[a])
      if ((c.x[a] - c.x[b]).norm() < 1.5 + 0.3) near.push_back(b);
    wrong += near != list.near_neighbor_vector(a);
  }
  return wrong;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("cell list equals brute force on random clouds", "[neighbors]",
                       ((int D), D), 2, 3) {
  for (unsigned seed : {1u, 2u, 3u})
  for (const auto storage : storages<D>) {
    auto c = random_cloud<D>(D == 2 ? 600 : 800, D == 2 ? 12.0 : 6.0, seed);
    NeighborList<D> list;
    list.set_storage(storage);
    list.build(c.x, c.h, 1.5, 2.0, 0.3);
    const auto brute = brute_force_neighbors<D>(c.x, c.h, 1.5, 2.0, 0.3);
    CHECK(as_lists(list, c.x.size()) == brute);
  }
}

// A rebuild searches once and appends to the buffers of the last build, which grow where it
// lists more pairs: rebuilt on a denser cloud, then a sparser one, then the first again.
TEMPLATE_TEST_CASE_SIG("a rebuilt list equals brute force, its near sub-list too",
                       "[neighbors]", ((int D), D), 2, 3) {
  for (const auto storage : storages<D>) {
    NeighborList<D> list;
    list.set_storage(storage);
    const double boxes[] = {D == 2 ? 12.0 : 6.0, D == 2 ? 8.0 : 4.5, D == 2 ? 16.0 : 8.0,
                            D == 2 ? 12.0 : 6.0};
    for (const double box : boxes) {
      auto c = random_cloud<D>(D == 2 ? 600 : 800, box, 9u);
      const std::size_t n = c.x.size();
      list.build(c.x, c.h, 1.5, 2.0, 0.3, 1.5);
      const auto brute = brute_force_neighbors<D>(c.x, c.h, 1.5, 2.0, 0.3);
      CAPTURE(box);
      CHECK(as_lists(list, n) == brute);
      CHECK(wrong_near_lists(list, c, brute) == 0);
    }
  }
}

// Each list is sorted through a bitmap of its index range where that range is short for the
// list's length (dense clouds above), by std::sort where it is long: a sparse cloud in random
// order, a few neighbours each, scattered over all 5000 indices.
TEMPLATE_TEST_CASE_SIG("cell list equals brute force on a sparse cloud in random order",
                       "[neighbors]", ((int D), D), 2, 3) {
  for (const auto storage : storages<D>) {
    auto c = random_cloud<D>(5000, D == 2 ? 100.0 : 28.0, 4u);
    NeighborList<D> list;
    list.set_storage(storage);
    list.build(c.x, c.h, 1.5, 2.0, 0.3);
    const auto brute = brute_force_neighbors<D>(c.x, c.h, 1.5, 2.0, 0.3);
    CHECK(list.pair_count() > 2000);
    CHECK(as_lists(list, c.x.size()) == brute);
  }
}

TEMPLATE_TEST_CASE_SIG("cell list equals brute force with a few particles of very large h",
                       "[neighbors]", ((int D), D), 2, 3) {
  // like the evaporated particles of a 3-D drop (h ~ 10 against ~2.3): the grid is sized for
  // the others and these search wider; ties among them (equal h) must list each pair once
  for (unsigned seed : {4u, 5u})
  for (const auto storage : storages<D>) {
    auto c = random_cloud<D>(D == 2 ? 900 : 1200, D == 2 ? 14.0 : 7.0, seed);
    const std::size_t n = c.x.size();
    // (the h = 400 one reaches further than the grid has buckets)
    const double wide_h[] = {10.0, 10.0, 10.0, 6.5, 6.5, 3.1, 25.0, 400.0};
    for (std::size_t k = 0; k < std::size(wide_h); ++k) c.h[(k * 131 + seed) % n] = wide_h[k];
    c.x[(6 * 131 + seed) % n] *= 3.0;  // the h = 25 one outside the cloud
    NeighborList<D> list;
    list.set_storage(storage);
    list.build(c.x, c.h, 1.5, 2.0, 0.3, 1.5);
    const auto brute = brute_force_neighbors<D>(c.x, c.h, 1.5, 2.0, 0.3);
    CHECK(as_lists(list, n) == brute);
    // and the near sub-list is the listed pairs within near + skin
    CHECK(wrong_near_lists(list, c, brute) == 0);
  }
}

TEST_CASE("neighbour list validity follows displacement and kernel growth", "[neighbors]") {
  auto c = random_cloud<2>(500, 10.0, 7);
  const double skin = 0.4, h0 = 1.5, coh = 2.0;
  NeighborList<2> list;
  list.build(c.x, c.h, h0, coh, skin);
  CHECK(list.still_valid(c.x, &c.h));

  // small moves and kernel growth within the skin budget: still valid, and every pair now in
  // range (without skin) is in the old list
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto moved = c;
  for (std::size_t i = 0; i < moved.x.size(); ++i) {
    moved.x[i] += Eigen::Vector2d(u(rng), u(rng)).normalized() * 0.09;
    moved.h[i] += 0.05;
  }
  REQUIRE(list.still_valid(moved.x, &moved.h));
  const auto now = brute_force_neighbors<2>(moved.x, moved.h, h0, coh, 0.0);
  std::size_t pairs_now = 0;
  for (const auto& l : now) pairs_now += l.size();
  CHECK(pairs_now > 1000);
  for (std::size_t a = 0; a < now.size(); ++a) {
    const auto listed = list.neighbor_vector(a);
    std::set<std::uint32_t> have(listed.begin(), listed.end());
    for (auto b : now[a]) CHECK(have.count(b) == 1);
  }
  // one particle moving past half the skin invalidates the list
  moved.x[0][0] += 0.25;
  CHECK_FALSE(list.still_valid(moved.x, &moved.h));
  // kernel growth alone can invalidate it, the displacement check alone does not see that
  auto grown = c;
  grown.h[3] += 0.25;
  CHECK(list.still_valid(grown.x, nullptr));
  CHECK_FALSE(list.still_valid(grown.x, &grown.h));
}

TEST_CASE("neighbour lists hold each pair once, sorted, at the lower index", "[neighbors]") {
  auto c = random_cloud<2>(400, 8.0, 5);
  for (const auto storage : storages<2>) {
  NeighborList<2> list;
  list.set_storage(storage);
  list.build(c.x, c.h, 1.5, 2.0, 0.2);
  std::size_t pairs = 0;
  for (std::size_t a = 0; a < c.x.size(); ++a) {
    const auto listed = list.neighbor_vector(a);
    CHECK(std::is_sorted(listed.begin(), listed.end()));
    for (auto b : listed) REQUIRE(b > a);
    pairs += listed.size();
  }
  CHECK(pairs == list.pair_count());
  CHECK(pairs > 2000);
  }
}

TEST_CASE("neighbour lists code index gaps of 2^16 and more", "[neighbors]") {
  // the lists store the gaps between sorted neighbour indices in 16-bit units, escaping the
  // longer ones: here three clusters whose members' indices lie 70,000 and 2^32 / 40,000 apart
  const std::size_t n = 140'003;
  std::vector<Eigen::Vector2d> x(n);
  std::vector<double> h(n, 1.0);
  for (std::size_t i = 0; i < n; ++i)  // a sparse line far from the clusters
    x[i] = Eigen::Vector2d(100.0 + 10.0 * static_cast<double>(i), 0.0);
  const std::size_t cluster[] = {0, 1, 70'000, 70'001, 140'002, 65'535, 65'536};
  for (std::size_t k = 0; k < std::size(cluster); ++k)
    x[cluster[k]] = Eigen::Vector2d(0.1 * static_cast<double>(k), 0.05 * static_cast<double>(k % 2));
  for (const auto storage : storages<2>) {
  NeighborList<2> list;
  list.set_storage(storage);
  list.build(x, h, 1.0, 2.0, 0.2, 1.0);
  const std::vector<std::uint32_t> of_0 = {1, 65'535, 65'536, 70'000, 70'001, 140'002};
  CHECK(list.neighbor_vector(0) == of_0);
  CHECK(list.near_neighbor_vector(0) == of_0);
  const std::vector<std::uint32_t> of_1 = {65'535, 65'536, 70'000, 70'001, 140'002};
  CHECK(list.neighbor_vector(1) == of_1);
  const std::vector<std::uint32_t> of_65535 = {65'536, 70'000, 70'001, 140'002};
  CHECK(list.neighbor_vector(65'535) == of_65535);
  CHECK(list.neighbor_vector(140'002).empty());
  CHECK(list.pair_count() == 21);
  }

  // the coding itself, with gaps just below, at and above 2^15 and 2^16 and near 2^32
  using List = NeighborList<2>;
  auto round_trip = [](std::size_t a, const std::vector<std::uint32_t>& sorted) {
    std::vector<std::uint16_t> units(3 * sorted.size() + 1);
    const List::Coded coded = List::encode_gaps(a, sorted.data(), sorted.size(), units.data());
    std::vector<std::uint32_t> back(sorted.size());
    if (coded.runs_or_escapes)
      List::decode_gaps(a, units.data(), sorted.size(), back.data());
    else
      List::decode_short_gaps(a, units.data(), sorted.size(), back.data());
    CHECK(back == sorted);
    return coded;
  };
  {
    const std::vector<std::uint32_t> sorted = {1, 32'768, 65'536, 98'303, 131'072, 131'073,
                                               4'000'000'000u};
    // gaps 1 and 32,767: a unit each; 32,768: escaped; 32,767: one; 32,769: escaped; a run of
    // one is a gap of one; escaped
    CHECK(List::coded_units(0, sorted.data(), sorted.size()) == 1 + 1 + 3 + 1 + 3 + 1 + 3);
    CHECK(round_trip(0, sorted).runs_or_escapes);
  }
  {
    // runs: 5 then 6..8 (a run of three), 10, 11 (a run of one is a gap), 20 then 21..22
    const std::vector<std::uint32_t> sorted = {5, 6, 7, 8, 10, 11, 20, 21, 22};
    CHECK(List::coded_units(4, sorted.data(), sorted.size()) == 2 + 1 + 1 + 2);
    CHECK(round_trip(4, sorted).runs_or_escapes);
    // no run and no escape: the prefix sum decodes it
    const std::vector<std::uint32_t> plain = {5, 7, 9, 40, 32'807};
    CHECK(List::coded_units(4, plain.data(), plain.size()) == 5);
    CHECK_FALSE(round_trip(4, plain).runs_or_escapes);
  }
  {
    // a run longer than one unit can hold: 1 + ceil(69,999 / 32,767) units
    std::vector<std::uint32_t> sorted(70'000);
    for (std::size_t k = 0; k < sorted.size(); ++k) sorted[k] = static_cast<std::uint32_t>(10 + k);
    CHECK(List::coded_units(3, sorted.data(), sorted.size()) == 1 + 3);
    round_trip(3, sorted);
  }
}

TEST_CASE("coded neighbour lists of a lattice take a fifth of the memory of indices", "[neighbors]") {
  // a 3-D lattice in its natural order, as a run starts: its rows are runs of indices
  const int side = 24;
  std::vector<Eigen::Vector3d> x;
  for (int k = 0; k < side; ++k)
    for (int j = 0; j < side; ++j)
      for (int i = 0; i < side; ++i) x.emplace_back(i, j, k);
  std::vector<double> h(x.size(), 2.0);
  NeighborList<3> indices, coded;
  coded.set_storage(NeighborList<3>::Storage::Coded);
  indices.build(x, h, 2.0, 2.0, 0.3, 2.0);
  coded.build(x, h, 2.0, 2.0, 0.3, 2.0);
  REQUIRE(coded.pair_count() == indices.pair_count());
  std::size_t differ = 0;
  for (std::size_t a = 0; a < x.size(); ++a)
    differ += coded.neighbor_vector(a) != indices.neighbor_vector(a) ||
              coded.near_neighbor_vector(a) != indices.near_neighbor_vector(a);
  CHECK(differ == 0);
  const double ratio = static_cast<double>(coded.bytes()) / static_cast<double>(indices.bytes());
  CAPTURE(ratio);
  // a 3-D lattice's ~140 neighbours lie in some 20 rows: a fifth of the bytes of indices
  CHECK(ratio > 0.15);
  CHECK(ratio < 0.25);
  // and the blocks hold little more than the units the lists take
  std::size_t coded_bytes = 0;
  for (std::size_t a = 0; a < x.size(); ++a) {
    const auto b = coded.neighbor_vector(a), near = coded.near_neighbor_vector(a);
    coded_bytes += 2 * (NeighborList<3>::coded_units(a, b.data(), b.size()) +
                        NeighborList<3>::coded_units(a, near.data(), near.size()));
  }
  CHECK(static_cast<double>(coded.bytes()) < 1.1 * static_cast<double>(coded_bytes));
}
