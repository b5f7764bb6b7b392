#include "render/view3d.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sphdrop::render {

Vec3 centre_of_mass(const FrameData& frame) {
  const auto it = frame.fields.find("mass");
  const bool weighted = it != frame.fields.end() && it->second.size() == frame.size();
  const bool has_z = frame.z.size() == frame.size();
  Vec3 sum;
  double total = 0;
  for (size_t i = 0; i < frame.size(); ++i) {
    const double m = weighted ? it->second[i] : 1.0;
    const Vec3 p{frame.x[i], frame.y[i], has_z ? frame.z[i] : 0.0};
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(m)) continue;
    sum = sum + m * p;
    total += m;
  }
  if (!(total > 0)) throw std::invalid_argument("centre of mass: the frame has no finite particle");
  return (1.0 / total) * sum;
}

FrameData subset(const FrameData& frame, const std::vector<size_t>& keep) {
  FrameData out;
  out.step = frame.step;
  out.time = frame.time;
  out.dimension = frame.dimension;
  const size_t n = frame.size();
  // `per` values per particle
  auto pick = [&](const std::vector<double>& from, std::vector<double>& to, size_t per) {
    if (from.size() != per * n) return;
    to.reserve(per * keep.size());
    for (size_t i : keep) to.insert(to.end(), from.begin() + per * i, from.begin() + per * (i + 1));
  };
  pick(frame.x, out.x, 1);
  pick(frame.y, out.y, 1);
  pick(frame.z, out.z, 1);
  for (const auto& [name, values] : frame.fields) pick(values, out.fields[name], 1);
  for (const auto& [name, values] : frame.vectors) pick(values, out.vectors[name], 3);
  return out;
}

std::vector<size_t> slab_indices(const FrameData& frame, double z0, double half_width) {
  if (frame.z.size() != frame.size())
    throw std::invalid_argument("slice: the frame has " + std::to_string(frame.z.size()) +
                                " z positions for " + std::to_string(frame.size()) + " particles");
  std::vector<size_t> keep;
  for (size_t i = 0; i < frame.size(); ++i)
    if (std::fabs(frame.z[i] - z0) < half_width) keep.push_back(i);
  return keep;
}

Camera fitted_camera(const FrameData& frame, double sphere_radius) {
  Camera camera;
  camera.target = centre_of_mass(frame);
  const bool has_z = frame.z.size() == frame.size();
  double reach = 0;
  for (size_t i = 0; i < frame.size(); ++i) {
    const Vec3 p{frame.x[i], frame.y[i], has_z ? frame.z[i] : 0.0};
    const double d = norm(p - camera.target);
    if (std::isfinite(d)) reach = std::max(reach, d);
  }
  camera.distance = fit_distance(reach + std::max(sphere_radius, 0.0) + 1e-9);
  return camera;
}

}  // namespace sphdrop::render
