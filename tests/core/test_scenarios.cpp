// The initial lattices (core/scenarios.h): which sites each shape keeps, checked site by site
// against the inscribed-ellipse test, and their count against the area (volume) of the shape.
#include "core/scenarios.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace sphdrop;

namespace {

InitialOptions options(std::vector<int> sides, LatticeShape shape) {
  InitialOptions in = RunConfig::defaults().initial;
  in.lattice = std::move(sides);
  in.shape = shape;
  in.spacing = 0.5;
  return in;
}

/// Every site of the full lattice, first index fastest, and whether it lies in the inscribed
/// ellipse (ellipsoid), computed here site by site.
template <int D>
std::vector<std::pair<typename Particles<D>::Vec, bool>> sites(const InitialOptions& in) {
  std::vector<std::pair<typename Particles<D>::Vec, bool>> out;
  const int n0 = in.lattice[0], n1 = in.lattice[1], n2 = D == 3 ? in.lattice[2] : 1;
  for (int k = 0; k < n2; ++k)
    for (int j = 0; j < n1; ++j)
      for (int i = 0; i < n0; ++i) {
        const int idx[3] = {i, j, k};
        typename Particles<D>::Vec x;
        double q = 0.0;
        for (int d = 0; d < D; ++d) {
          const int n = in.lattice[d];
          x[d] = (idx[d] - 0.5 * (n - 1)) * in.spacing;
          const double u = (2.0 * idx[d] - (n - 1)) / n;
          q += u * u;
        }
        out.push_back({x, q <= 1.0});
      }
  return out;
}

template <int D>
void check_against_sites(const InitialOptions& in) {
  const Particles<D> p = make_lattice<D>(in);
  REQUIRE(static_cast<long>(p.size()) == lattice_site_count(in));
  std::size_t a = 0;
  for (const auto& [x, inside] : sites<D>(in)) {
    if (in.shape == LatticeShape::Round && !inside) continue;
    REQUIRE(a < p.size());
    CHECK((p.x[a] - x).norm() == 0.0);
    CHECK(p.m[a] == in.mass);
    CHECK(p.id[a] == static_cast<std::int64_t>(a));
    ++a;
  }
  CHECK(a == p.size());
}

}  // namespace

TEST_CASE("the square lattice keeps every site, the first index fastest") {
  check_against_sites<2>(options({7, 5}, LatticeShape::Square));
  check_against_sites<3>(options({4, 3, 5}, LatticeShape::Square));
  CHECK(lattice_site_count(options({30, 30}, LatticeShape::Square)) == 900);
}

TEST_CASE("the round lattice keeps exactly the sites inside the inscribed disc or ball") {
  check_against_sites<2>(options({30, 30}, LatticeShape::Round));
  check_against_sites<2>(options({31, 31}, LatticeShape::Round));
  check_against_sites<2>(options({40, 17}, LatticeShape::Round));  // an ellipse
  check_against_sites<3>(options({13, 13, 13}, LatticeShape::Round));
  check_against_sites<3>(options({12, 9, 7}, LatticeShape::Round));
  check_against_sites<2>(options({1, 1}, LatticeShape::Round));
  check_against_sites<3>(options({2, 2, 2}, LatticeShape::Round));
}

TEST_CASE("the round lattice's count is the disc's area (ball's volume) in sites") {
  const double pi = std::acos(-1.0);
  const long disc = lattice_site_count(options({100, 100}, LatticeShape::Round));
  CHECK(disc == Approx(pi / 4 * 100 * 100).epsilon(0.01));
  const long ball = lattice_site_count(options({33, 33, 33}, LatticeShape::Round));
  CHECK(ball == Approx(pi / 6 * 33 * 33 * 33).epsilon(0.01));
}

TEST_CASE("the round lattice is centred: its centre of mass is the origin") {
  for (const auto& sides : {std::vector<int>{30, 30, 30}, std::vector<int>{31, 20, 9}}) {
    const Particles<3> p = make_lattice<3>(options(sides, LatticeShape::Round));
    Particles<3>::Vec com = Particles<3>::Vec::Zero();
    for (const auto& x : p.x) com += x;
    CHECK(com.norm() / static_cast<double>(p.size()) < 1e-12);
  }
}

TEST_CASE("initial.shape is read from the configuration and checked") {
  config::json doc = {{"initial", {{"shape", "round"}}}};
  CHECK(RunConfig::from_json(doc).initial.shape == LatticeShape::Round);
  CHECK(RunConfig::from_json(config::json::object()).initial.shape == LatticeShape::Square);
  doc["initial"]["shape"] = "hexagon";
  try {
    RunConfig::from_json(doc);
    FAIL("a shape that is not a choice was accepted");
  } catch (const config::ConfigError& e) {
    CHECK_THAT(e.what(), Catch::Contains("initial/shape"));
  }
}
