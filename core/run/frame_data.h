// What a renderer needs of one particle snapshot: positions and the particle fields of
// core/io/fields.h by name (scalars and vectors). Produced by the run driver and by reading .vtp
// snapshots.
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
  /// Scalar fields by name: every colour field of core/io/fields.h (particle_fields() with
  /// colour = true: "density", "speed", "temperature", ...); labels and units are there.
  std::map<std::string, std::vector<double>> fields;
  /// Vector fields by name, three components per particle interleaved (z = 0 in 2-D): every
  /// field of core/io/fields.h with three components ("velocity").
  std::map<std::string, std::vector<double>> vectors;
  size_t size() const { return x.size(); }
};

}  // namespace sphdrop
