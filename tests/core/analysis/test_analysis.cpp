// sphdrop analyze's measurements on synthetic inputs with known answers.
#include "core/analysis/analysis.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace sphdrop::analysis;

namespace {
constexpr double pi = 3.14159265358979323846;

struct Cloud {
  std::vector<double> x, y, m;
};

// uniform points in the ellipse x^2/a^2 + y^2/b^2 < 1, centred at (cx, cy)
Cloud uniform_ellipse(double a, double b, std::size_t n, double cx = 0, double cy = 0) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Cloud c;
  while (c.x.size() < n) {
    const double px = u(rng), py = u(rng);
    if (px * px + py * py >= 1) continue;
    c.x.push_back(cx + a * px);
    c.y.push_back(cy + b * py);
    c.m.push_back(1.0);
  }
  return c;
}
}  // namespace

TEST_CASE("a uniform disc: radius, flat profile, sharp edge", "[analysis]") {
  const double R = 12.0;
  const Cloud c = uniform_ellipse(R, R, 200000, 3.0, -2.0);
  const Shape s = shape(c.x, c.y, c.m);
  CHECK(s.cx == Approx(3.0).margin(0.05));
  CHECK(s.radius == Approx(R).epsilon(0.005));
  CHECK(s.aspect_ratio == Approx(1.0).margin(0.01));
  const RadialProfile p = radial_profile(c.x, c.y, c.m, 0.2);
  const double n = 200000 / (pi * R * R);
  CHECK(p.core_density == Approx(n).epsilon(0.01));
  // a step at R: the 90 % and 10 % points are within about a bin of R
  CHECK(p.r90 == Approx(R).margin(0.3));
  CHECK(p.r10 == Approx(R).margin(0.3));
  CHECK(p.width() < 0.4);
}

TEST_CASE("a known ellipse: aspect ratio and deformation", "[analysis]") {
  const Cloud c = uniform_ellipse(4.0, 12.0, 100000);  // b along y: prolate in y
  const Shape s = shape(c.x, c.y, c.m);
  CHECK(s.aspect_ratio == Approx(3.0).epsilon(0.01));
  // I_yy/I_xx = 9: D = (9 - 1)/(9 + 1)
  CHECK(s.deformation == Approx(0.8).epsilon(0.01));
}

TEST_CASE("concentric surface rings are counted from the outside in", "[analysis]") {
  // a disordered core of radius 7 and four full rings at 8, 9, 10, 11 (spacing ~0.75)
  Cloud c = uniform_ellipse(7.0, 7.0, 270);
  const double radii[] = {8.0, 9.0, 10.0, 11.0};
  for (double r : radii) {
    const int n = static_cast<int>(2 * pi * r / 0.75);
    for (int k = 0; k < n; ++k) {
      c.x.push_back(r * std::cos(2 * pi * k / n));
      c.y.push_back(r * std::sin(2 * pi * k / n));
    }
  }
  const RingStructure rs = ring_structure(c.x, c.y, 0.1875, 0.75);
  CHECK(rs.rings == 4);
  CHECK(rs.outer_radius == Approx(11.0).margin(0.1));
  CHECK(rs.thickness == Approx(3.75).margin(0.2));
  // one ring around a disordered disc
  Cloud one = uniform_ellipse(10.3, 10.3, 600);
  for (int k = 0; k < 92; ++k) {
    one.x.push_back(11.0 * std::cos(2 * pi * k / 92));
    one.y.push_back(11.0 * std::sin(2 * pi * k / 92));
  }
  CHECK(ring_structure(one.x, one.y, 0.1875, 0.75).rings == 1);
  // a half-empty ring is not a ring
  Cloud partial = uniform_ellipse(10.3, 10.3, 600);
  for (int k = 0; k < 20; ++k) {
    partial.x.push_back(11.0 * std::cos(2 * pi * k / 92));
    partial.y.push_back(11.0 * std::sin(2 * pi * k / 92));
  }
  CHECK(ring_structure(partial.x, partial.y, 0.1875, 0.75).rings == 0);
}

TEST_CASE("a damped sine D(t): crossings, extrema, period and decay", "[analysis]") {
  const double omega = 2 * pi / 110.0, gamma = 0.004, A = 0.8;
  std::vector<double> t, D;
  for (double s = 0; s <= 400; s += 0.1) {
    t.push_back(s);
    D.push_back(A * std::exp(-gamma * s) * std::cos(omega * s));
  }
  const Oscillation o = oscillation(t, D);
  REQUIRE(o.zero_crossings.size() >= 6);
  for (std::size_t k = 0; k < o.zero_crossings.size(); ++k)
    CHECK(o.zero_crossings[k] == Approx((0.5 + k) * pi / omega).epsilon(1e-4));
  CHECK(o.period == Approx(110.0).epsilon(1e-4));
  REQUIRE(o.extrema.size() >= 3);
  // extrema of e^{-gt} cos(wt) sit where tan(wt) = -g/w, slightly before k pi / w
  const double shift = std::atan(gamma / omega) / omega;
  CHECK(o.extrema[0][0] == Approx(pi / omega - shift).epsilon(1e-3));
  CHECK(o.extrema[0][1] < 0);
  CHECK(o.decay_rate == Approx(gamma).epsilon(0.01));
}

TEST_CASE("extrema of a D(t) that oscillates about a deformed shape", "[analysis]") {
  // released from D = 0.18 towards an offset of -0.09 (a body with a yield stress): D crosses
  // zero once, then turns at every half-period without crossing again
  const double omega = 2 * pi / 30.0, gamma = 0.05, offset = -0.09, A = 0.27;
  std::vector<double> t, D;
  for (double s = 0; s <= 100; s += 0.1) {
    t.push_back(s);
    D.push_back(offset + A * std::exp(-gamma * s) * std::cos(omega * s));
  }
  const Oscillation o = oscillation(t, D);
  CHECK(o.zero_crossings.size() == 1);
  const double shift = std::atan(gamma / omega) / omega;
  REQUIRE(o.extrema.size() == 5);  // a sixth is not confirmed by t = 100
  for (std::size_t k = 0; k < o.extrema.size(); ++k) {
    CAPTURE(k);
    CHECK(o.extrema[k][0] == Approx((k + 1) * pi / omega - shift).epsilon(1e-3));
    const double s = o.extrema[k][0];
    CHECK(o.extrema[k][1] ==
          Approx(offset + A * std::exp(-gamma * s) * std::cos(omega * s)).epsilon(1e-4));
  }
  CHECK(o.extrema[0][1] < o.extrema[1][1]);  // a minimum, then a maximum, both below zero
  CHECK(o.extrema[1][1] < 0);

  // wiggles below 2 % of max |D| are not turning points; a larger one is
  std::vector<double> flat(t.size());
  for (std::size_t i = 0; i < t.size(); ++i)
    flat[i] = 0.2 - 0.001 * t[i] + 0.003 * std::sin(2 * pi * t[i] / 7.0);
  CHECK(oscillation(t, flat).extrema.empty());
  for (std::size_t i = 0; i < t.size(); ++i)
    flat[i] = 0.2 - 0.001 * t[i] + 0.01 * std::sin(2 * pi * t[i] / 7.0);
  CHECK(oscillation(t, flat).extrema.size() > 20);
}

TEST_CASE("dissipation time of a kinetic-energy history", "[analysis]") {
  std::vector<double> t, ke;
  for (double s = 0; s <= 200; s += 0.5) {
    t.push_back(s);
    ke.push_back(s < 10 ? s : 10 * std::exp(-(s - 10) / 20.0));  // peak 10 at t = 10
  }
  const Dissipation d = dissipation(t, ke, 0.05);
  CHECK(d.ke_max == Approx(10.0));
  CHECK(d.t_ke_max == Approx(10.0));
  CHECK(d.t_dissipated == Approx(10 + 20 * std::log(20.0)).epsilon(1e-3));
  CHECK(dissipation(t, std::vector<double>(t.size(), 1.0)).t_dissipated < 0);
}

TEST_CASE("pairing: a lattice has none, a lattice of close pairs is all paired", "[analysis]") {
  Cloud lattice, pairs;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) {
      lattice.x.push_back(i * 0.75);
      lattice.y.push_back(j * 0.75);
      pairs.x.push_back(i * 1.5);
      pairs.y.push_back(j * 1.5);
      pairs.x.push_back(i * 1.5 + 0.2);  // a partner 0.2 away
      pairs.y.push_back(j * 1.5);
    }
  const std::vector<unsigned char> all_l(lattice.x.size(), 1), all_p(pairs.x.size(), 1);
  const Pairing pl = pairing(lattice.x, lattice.y, all_l, 0.75);
  CHECK(pl.median_nearest == Approx(0.75));
  CHECK(pl.paired_fraction == 0.0);
  // pairs 0.2 apart on a 1.5 grid: two particles per 1.5^2, mean spacing 1.5/sqrt(2)
  const Pairing pp = pairing(pairs.x, pairs.y, all_p, 1.5 / std::sqrt(2.0));
  CHECK(pp.median_nearest == Approx(0.2));
  CHECK(pp.paired_fraction == 1.0);
  // half of the lattice sites get a close partner
  Cloud mixed = lattice;
  for (std::size_t i = 0; i < lattice.x.size(); i += 2) {
    mixed.x.push_back(lattice.x[i] + 0.1);
    mixed.y.push_back(lattice.y[i]);
  }
  const std::vector<unsigned char> all_m(mixed.x.size(), 1);
  const Pairing pm = pairing(mixed.x, mixed.y, all_m, 0.75 / std::sqrt(1.5));
  CHECK(pm.paired_fraction == Approx(400.0 / 600.0));
}

TEST_CASE("tangential migration: zero for an affine flow, positive towards the y tips", "[analysis]") {
  const Cloud disc = uniform_ellipse(12.0, 12.0, 20000);
  // homogeneous stretch of the disc into an ellipse: no migration
  Cloud stretched = disc;
  for (std::size_t i = 0; i < disc.x.size(); ++i) {
    stretched.x[i] = disc.x[i] / 1.7 + 3.0;
    stretched.y[i] = disc.y[i] * 1.7 - 1.0;
  }
  const TangentialMigration none = tangential_migration(disc.x, disc.y, stretched.x, stretched.y);
  CHECK(none.particles > 2000);
  CHECK(std::abs(none.shift) < 1e-3);
  // boundary particles slide along the rim towards y = +-R: |sin phi| grows
  Cloud slid = disc;
  for (std::size_t i = 0; i < disc.x.size(); ++i) {
    const double r = std::hypot(disc.x[i], disc.y[i]);
    if (r < 10.5) continue;
    double phi = std::atan2(disc.y[i], disc.x[i]);
    const double tip = disc.y[i] >= 0 ? pi / 2 : -pi / 2;
    phi += 0.2 * (tip - phi > pi ? tip - phi - 2 * pi : tip - phi < -pi ? tip - phi + 2 * pi : tip - phi);
    slid.x[i] = r * std::cos(phi);
    slid.y[i] = r * std::sin(phi);
  }
  const TangentialMigration towards = tangential_migration(disc.x, disc.y, slid.x, slid.y);
  CHECK(towards.shift > 0.03);
  const TangentialMigration back = tangential_migration(slid.x, slid.y, disc.x, disc.y);
  CHECK(back.shift < -0.03);
}

TEST_CASE("surface layers by density deficit: only the thinned rings count", "[analysis]") {
  // a disc of bulk density 1.83 with rings outside: `thin` of them at 0.8 x bulk density,
  // the inner ones at bulk density (crystalline order that is not a density deficit)
  auto drop = [](int thin) {
    Cloud c = uniform_ellipse(7.0, 7.0, 270);
    std::vector<double> rho(c.x.size(), 1.83);
    const double radii[] = {8.0, 8.75, 9.5, 10.25};
    for (int k = 0; k < 4; ++k) {
      const int n = static_cast<int>(2 * pi * radii[k] / 0.75);
      for (int j = 0; j < n; ++j) {
        c.x.push_back(radii[k] * std::cos(2 * pi * (j + 0.5 * k) / n));
        c.y.push_back(radii[k] * std::sin(2 * pi * (j + 0.5 * k) / n));
        rho.push_back(k >= 4 - thin ? 0.8 * 1.83 : 1.83);
      }
    }
    return surface_layers(c.x, c.y, rho, 0.1875);
  };
  const SurfaceLayers one = drop(1), two = drop(2), none = drop(0);
  CHECK(one.layers == 1);
  CHECK(one.deficit_particles == static_cast<std::size_t>(2 * pi * 10.25 / 0.75));
  CHECK(one.r_mean == Approx(10.25).margin(0.02));  // about the centre of mass
  CHECK(one.bulk_density == Approx(1.83));
  CHECK(two.layers == 2);
  CHECK(two.r_inner == Approx(9.5).margin(0.2));
  CHECK(none.layers == 0);
  CHECK(none.deficit_particles == 0);
  // equivalent layers: deficit particles over one ring of the bulk spacing (here close to 0.75)
  CHECK(one.equivalent_layers == Approx(1.0).margin(0.25));
  CHECK(two.equivalent_layers == Approx(2.0).margin(0.5));
}

TEST_CASE("a/b by particle extents along the principal axes", "[analysis]") {
  Cloud c = uniform_ellipse(6.0, 2.0, 40000);
  const double angle = 0.5;  // rotate by 0.5 rad
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    const double x = c.x[i], y = c.y[i];
    c.x[i] = std::cos(angle) * x - std::sin(angle) * y + 4.0;
    c.y[i] = std::sin(angle) * x + std::cos(angle) * y - 1.0;
  }
  const ExtentShape e = extent_shape(c.x, c.y);
  CHECK(e.semi_major == Approx(6.0).margin(0.05));
  CHECK(e.semi_minor == Approx(2.0).margin(0.05));
  CHECK(e.aspect_ratio == Approx(3.0).epsilon(0.03));
  CHECK(e.angle == Approx(angle).margin(0.01));
  // inertia and extents agree for a uniform ellipse, not for a disc with two tips
  CHECK(shape(c.x, c.y, c.m).aspect_ratio == Approx(3.0).epsilon(0.01));
  Cloud tipped = uniform_ellipse(5.0, 5.0, 5000);
  for (int k = 0; k < 20; ++k)  // two short spikes along x, out to 7.5
    for (double sign : {-1.0, 1.0}) {
      tipped.x.push_back(sign * (5.0 + 0.125 * (k + 1))), tipped.y.push_back(0);
      tipped.m.push_back(1);
    }
  CHECK(extent_shape(tipped.x, tipped.y).aspect_ratio == Approx(1.5).epsilon(0.05));
  CHECK(shape(tipped.x, tipped.y, tipped.m).aspect_ratio < 1.05);
}

TEST_CASE("field texture: a checkerboard, a smooth gradient and noise", "[analysis]") {
  Cloud c;
  std::vector<double> checker, smooth, noise;
  std::mt19937 rng(9);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j) {
      c.x.push_back(0.75 * i), c.y.push_back(0.75 * j);
      checker.push_back(0.32 + 0.016 * ((i + j) % 2 ? 1 : -1));
      smooth.push_back(0.32 + 0.001 * i);
      noise.push_back(0.32 + 0.01 * n01(rng));
    }
  const std::vector<unsigned char> all(c.x.size(), 1);
  const double shell = 1.1 * 0.75;  // the four nearest neighbours of the square lattice
  const FieldTexture ch = field_texture(c.x, c.y, checker, all, shell);
  CHECK(ch.neighbour_correlation < -0.95);
  CHECK(ch.sd == Approx(0.016).epsilon(0.01));
  CHECK(ch.smoothed_sd < 0.25 * ch.sd);
  CHECK(ch.max - ch.min == Approx(0.032));
  const FieldTexture sm = field_texture(c.x, c.y, smooth, all, shell);
  CHECK(sm.neighbour_correlation > 0.95);
  CHECK(sm.smoothed_sd == Approx(sm.sd).epsilon(0.1));
  const FieldTexture no = field_texture(c.x, c.y, noise, all, shell);
  CHECK(std::abs(no.neighbour_correlation) < 0.1);
  // only the selected particles: the left half alone
  std::vector<unsigned char> left(c.x.size(), 0);
  for (std::size_t k = 0; k < c.x.size(); ++k) left[k] = c.x[k] < 0.75 * 15;
  CHECK(field_texture(c.x, c.y, smooth, left, shell).particles == 450);
}
