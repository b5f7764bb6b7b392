// The orbit camera: its axes at the reference angles, the CPU projection against the GL
// matrices, fitting and its inverse.
#include "render/camera.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sphdrop::render;

namespace {
std::array<double, 4> times(const std::array<float, 16>& m, std::array<double, 4> v) {
  std::array<double, 4> out{};
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 4; ++col) out[row] += m[col * 4 + row] * v[col];
  return out;
}
void check_vec(Vec3 a, Vec3 b) {
  CHECK(a.x == Approx(b.x).margin(1e-12));
  CHECK(a.y == Approx(b.y).margin(1e-12));
  CHECK(a.z == Approx(b.z).margin(1e-12));
}
}  // namespace

TEST_CASE("at azimuth 0 and elevation 0 the camera sees the x-y plane like the 2-D figures", "[camera]") {
  Camera c;
  c.azimuth_deg = 0, c.elevation_deg = 0, c.distance = 10;
  check_vec(c.eye(), {0, 0, 10});
  check_vec(c.forward(), {0, 0, -1});
  check_vec(c.right(), {1, 0, 0});
  check_vec(c.up(), {0, 1, 0});
  c.azimuth_deg = 90;  // from +x: screen right is -z
  check_vec(c.eye(), {10, 0, 0});
  check_vec(c.right(), {0, 0, -1});
  c.azimuth_deg = 0, c.elevation_deg = 90;  // straight down: x right, -z up
  check_vec(c.right(), {1, 0, 0});
  check_vec(c.up(), {0, 0, -1});
}

TEST_CASE("the CPU projection agrees with the view and projection matrices", "[camera]") {
  Camera c;
  c.azimuth_deg = 35, c.elevation_deg = 25, c.distance = 30, c.target = {1, 2, 3};
  const PixelRect viewport{10, 20, 300, 300};
  const auto view = view_matrix(c);
  const auto proj = projection_matrix(c, 1.0, 1.0, 100.0);
  for (const Vec3 p : {Vec3{1, 2, 3}, Vec3{5, -4, 2}, Vec3{-6, 8, 9}}) {
    const auto eye_space = times(view, {p.x, p.y, p.z, 1});
    const auto clip = times(proj, eye_space);
    const double px = viewport.x + (clip[0] / clip[3] + 1) / 2 * viewport.w;
    const double py = viewport.y + (1 - clip[1] / clip[3]) / 2 * viewport.h;
    const Projected q = project(c, viewport, p);
    CHECK(q.px == Approx(px).epsilon(1e-5));
    CHECK(q.py == Approx(py).epsilon(1e-5));
    CHECK(q.depth == Approx(-eye_space[2]).epsilon(1e-6));
  }
  // The target lands in the middle of the viewport.
  const Projected t = project(c, viewport, c.target);
  CHECK(t.px == Approx(160));
  CHECK(t.py == Approx(170));
}

TEST_CASE("a fitted distance frames the ball it was fitted to", "[camera]") {
  Camera c;
  c.distance = fit_distance(7.0);
  CHECK(framed_radius(c) == Approx(7.0));
  // The ball's silhouette edge (tangent from the eye) stays inside the viewport.
  const double half_angle = std::asin(7.0 / c.distance);
  CHECK(half_angle < 0.5 * kFieldOfViewDeg * 3.14159265358979 / 180);
}
