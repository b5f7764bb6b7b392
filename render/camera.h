// The perspective camera of the lit 3-D views. It orbits its target: at azimuth 0 and
// elevation 0 it sits on the +z side looking towards -z with x to the right and y up (the
// orientation of the 2-D figures and of the slice); the azimuth turns it about the y axis from
// +z towards +x, the elevation lifts it above the x-z plane.
#pragma once

#include "render/image.h"

#include <array>

namespace sphdrop::render {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  friend Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
  friend Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
  friend Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
};
double dot(Vec3 a, Vec3 b);
Vec3 cross(Vec3 a, Vec3 b);
double norm(Vec3 a);
Vec3 normalised(Vec3 a);

/// The default vertical field of view.
inline constexpr double kFieldOfViewDeg = 30.0;

struct Camera {
  double azimuth_deg = 35.0, elevation_deg = 25.0;
  double distance = 10.0;  // from the target, > 0
  Vec3 target;
  double fov_deg = kFieldOfViewDeg;  // vertical field of view

  Vec3 eye() const;
  Vec3 forward() const;  // unit vector from the eye towards the target
  Vec3 right() const;    // unit, screen x
  Vec3 up() const;       // unit, screen y (up)
  bool valid() const;    // finite, distance > 0, 1 < fov < 170 degrees
};

/// The distance at which a ball of `radius` about the target fills the view with a small margin.
double fit_distance(double radius, double fov_deg = kFieldOfViewDeg);
/// The inverse: the radius of the ball about the target that the camera's view frames.
double framed_radius(const Camera& camera);

/// Where a point lands on a viewport: continuous pixel coordinates (y down) and its depth
/// along the view direction (distance in front of the eye; <= 0 behind it).
struct Projected {
  double px = 0, py = 0, depth = 0;
};
Projected project(const Camera& camera, const PixelRect& viewport, Vec3 point);

/// Column-major 4x4 matrices for OpenGL: world -> view (eye at the origin looking down -z) and
/// the perspective projection for a viewport of aspect w/h with the given clip distances.
std::array<float, 16> view_matrix(const Camera& camera);
std::array<float, 16> projection_matrix(const Camera& camera, double aspect, double near_clip,
                                        double far_clip);

/// World size of one pixel at unit distance in front of the eye, for a viewport `height` px tall.
double pixel_angle(const Camera& camera, int height);

}  // namespace sphdrop::render
