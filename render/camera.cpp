#include "render/camera.h"

#include <cmath>

namespace sphdrop::render {
namespace {
constexpr double kPi = 3.14159265358979323846;
double radians(double degrees) { return degrees * kPi / 180.0; }
}  // namespace

double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double norm(Vec3 a) { return std::sqrt(dot(a, a)); }
Vec3 normalised(Vec3 a) {
  const double n = norm(a);
  return n > 0 ? (1.0 / n) * a : a;
}

Vec3 Camera::eye() const {
  const double az = radians(azimuth_deg), el = radians(elevation_deg);
  const Vec3 offset{std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az)};
  return target + distance * offset;
}

Vec3 Camera::forward() const { return normalised(target - eye()); }

Vec3 Camera::right() const {
  const Vec3 r = cross(forward(), {0, 1, 0});
  if (norm(r) > 1e-9) return normalised(r);
  // Looking straight down or up: screen x is the azimuth's own right-hand direction.
  const double az = radians(azimuth_deg);
  return {std::cos(az), 0, -std::sin(az)};
}

Vec3 Camera::up() const { return cross(right(), forward()); }

bool Camera::valid() const {
  return std::isfinite(azimuth_deg) && std::isfinite(elevation_deg) && std::isfinite(distance) &&
         distance > 0 && std::isfinite(target.x) && std::isfinite(target.y) &&
         std::isfinite(target.z) && fov_deg > 1 && fov_deg < 170;
}

double fit_distance(double radius, double fov_deg) {
  return 1.08 * radius / std::sin(0.5 * radians(fov_deg));  // framed_radius inverts it
}

double framed_radius(const Camera& camera) {
  return camera.distance * std::sin(0.5 * radians(camera.fov_deg)) / 1.08;
}

double pixel_angle(const Camera& camera, int height) {
  return 2.0 * std::tan(0.5 * radians(camera.fov_deg)) / height;
}

Projected project(const Camera& camera, const PixelRect& viewport, Vec3 point) {
  const Vec3 d = point - camera.eye();
  const double depth = dot(d, camera.forward());
  const double scale = 1.0 / (depth * pixel_angle(camera, viewport.h));  // pixels per unit
  return {viewport.x + 0.5 * viewport.w + dot(d, camera.right()) * scale,
          viewport.y + 0.5 * viewport.h - dot(d, camera.up()) * scale, depth};
}

std::array<float, 16> view_matrix(const Camera& camera) {
  const Vec3 r = camera.right(), u = camera.up(), f = camera.forward(), e = camera.eye();
  // Rows: right, up, -forward; translation by -eye.
  return {static_cast<float>(r.x), static_cast<float>(u.x), static_cast<float>(-f.x), 0.0f,
          static_cast<float>(r.y), static_cast<float>(u.y), static_cast<float>(-f.y), 0.0f,
          static_cast<float>(r.z), static_cast<float>(u.z), static_cast<float>(-f.z), 0.0f,
          static_cast<float>(-dot(r, e)), static_cast<float>(-dot(u, e)),
          static_cast<float>(dot(f, e)), 1.0f};
}

std::array<float, 16> projection_matrix(const Camera& camera, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(0.5 * radians(camera.fov_deg));
  std::array<float, 16> m{};
  m[0] = static_cast<float>(t / aspect);
  m[5] = static_cast<float>(t);
  m[10] = static_cast<float>((f + n) / (n - f));
  m[11] = -1.0f;
  m[14] = static_cast<float>(2.0 * f * n / (n - f));
  return m;
}

}  // namespace sphdrop::render
