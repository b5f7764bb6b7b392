// What a renderer needs of one particle snapshot: positions projected on the (x, y) plane and
// named per-particle scalar fields. Produced by the run driver and by reading .vtp snapshots.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace sphdrop {

struct FrameData {
  long step = 0;
  double time = 0.0;
  int dimension = 2;
  std::vector<double> x, y;  // particle positions (3-D runs: projected onto z = 0)
  /// Scalar fields by name: every colour field of core/io/fields.h (particle_fields() with
  /// colour = true: "density", "speed", "temperature", ...); labels and units are there.
  std::map<std::string, std::vector<double>> fields;
  size_t size() const { return x.size(); }
};

}  // namespace sphdrop
