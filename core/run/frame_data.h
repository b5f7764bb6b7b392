// What a renderer needs of one particle snapshot: positions, velocities and named per-particle
// scalar fields. Produced by the run driver and by reading .vtp snapshots.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace sphdrop {

struct FrameData {
  long step = 0;
  double time = 0.0;
  int dimension = 2;
  std::vector<double> x, y;  // particle positions
  std::vector<double> z;     // third coordinate (3-D runs; empty in 2-D)
  std::vector<double> vx, vy, vz;  // velocity components (empty when unknown; vz empty in 2-D)
  /// Scalar fields by name: every colour field of core/io/fields.h (particle_fields() with
  /// colour = true: "density", "speed", "temperature", ...); labels and units are there.
  std::map<std::string, std::vector<double>> fields;
  size_t size() const { return x.size(); }
};

}  // namespace sphdrop
