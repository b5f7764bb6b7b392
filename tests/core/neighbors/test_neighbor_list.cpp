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

template <int D>
std::vector<std::vector<std::uint32_t>> as_lists(const NeighborList<D>& list, std::size_t n) {
  std::vector<std::vector<std::uint32_t>> out(n);
  for (std::size_t a = 0; a < n; ++a) out[a].assign(list.begin(a), list.end(a));
  return out;
}

}  // namespace

TEMPLATE_TEST_CASE_SIG("cell list equals brute force on random clouds", "[neighbors]",
                       ((int D), D), 2, 3) {
  for (unsigned seed : {1u, 2u, 3u}) {
    auto c = random_cloud<D>(D == 2 ? 600 : 800, D == 2 ? 12.0 : 6.0, seed);
    NeighborList<D> list;
    list.build(c.x, c.h, 1.5, 2.0, 0.3);
    const auto brute = brute_force_neighbors<D>(c.x, c.h, 1.5, 2.0, 0.3);
    CHECK(as_lists(list, c.x.size()) == brute);
  }
}

TEMPLATE_TEST_CASE_SIG("cell list equals brute force with a few particles of very large h",
                       "[neighbors]", ((int D), D), 2, 3) {
  // like the evaporated particles of a 3-D drop (h ~ 10 against ~2.3): the grid is sized for
  // the others and these search wider; ties among them (equal h) must list each pair once
  for (unsigned seed : {4u, 5u}) {
    auto c = random_cloud<D>(D == 2 ? 900 : 1200, D == 2 ? 14.0 : 7.0, seed);
    const std::size_t n = c.x.size();
    // (the h = 400 one reaches further than the grid has buckets)
    const double wide_h[] = {10.0, 10.0, 10.0, 6.5, 6.5, 3.1, 25.0, 400.0};
    for (std::size_t k = 0; k < std::size(wide_h); ++k) c.h[(k * 131 + seed) % n] = wide_h[k];
    c.x[(6 * 131 + seed) % n] *= 3.0;  // the h = 25 one outside the cloud
    NeighborList<D> list;
    list.build(c.x, c.h, 1.5, 2.0, 0.3, 1.5);
    const auto brute = brute_force_neighbors<D>(c.x, c.h, 1.5, 2.0, 0.3);
    CHECK(as_lists(list, n) == brute);
    // and the near sub-list is the listed pairs within near + skin
    std::size_t wrong = 0;
    for (std::size_t a = 0; a < n; ++a) {
      std::vector<std::uint32_t> near;
      for (std::uint32_t b : brute[a])
        if ((c.x[a] - c.x[b]).norm() < 1.5 + 0.3) near.push_back(b);
      wrong += near != std::vector<std::uint32_t>(list.near_begin(a), list.near_end(a));
    }
    CHECK(wrong == 0);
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
    std::set<std::uint32_t> have(list.begin(a), list.end(a));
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
  NeighborList<2> list;
  list.build(c.x, c.h, 1.5, 2.0, 0.2);
  std::size_t pairs = 0;
  for (std::size_t a = 0; a < c.x.size(); ++a) {
    CHECK(std::is_sorted(list.begin(a), list.end(a)));
    for (auto it = list.begin(a); it != list.end(a); ++it) REQUIRE(*it > a);
    pairs += list.end(a) - list.begin(a);
  }
  CHECK(pairs == list.pair_count());
  CHECK(pairs > 2000);
}
