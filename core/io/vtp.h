// VTK XML PolyData (.vtp) particle snapshots and the .pvd collection that lists them, readable
// by ParaView, VisIt, VTK, pyvista and meshio. ASCII encoding, full double precision.
#pragma once

#include "core/particles.h"
#include "core/run/frame_data.h"

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

namespace sphdrop::io {

/// One point-data array: `components` values per point, interleaved.
struct PointArray {
  std::string name;
  int components = 1;
  std::vector<double> values;
  bool integer = false;  // written as Int64 (ids)
};

struct Snapshot {
  long step = 0;
  double time = 0.0;
  int dimension = 2;
  std::vector<double> points;  // 3 per particle (z = 0 in 2-D)
  std::vector<PointArray> arrays;
};

/// Writes atomically (temporary file, then rename).
void write_vtp(const std::filesystem::path& path, const Snapshot& snapshot);
/// The snapshot of particles p, written atomically and streamed from p: the same file as
/// write_vtp of a Snapshot holding their fields, without copying them (at the end of a 3-D
/// run's time loop the copies were its peak of memory, 112 B a particle).
template <int D>
void write_vtp(const std::filesystem::path& path, long step, double time, const Particles<D>& p);
/// The VTP text of a snapshot, streamed (write_vtp writes it atomically to a file).
void write_vtp_text(std::ostream& os, const Snapshot& snapshot);

/// Reads a file written by write_vtp. Throws std::runtime_error naming the file on bad input.
Snapshot read_vtp(const std::filesystem::path& path);

/// Converts a snapshot to what a renderer needs: the positions (z only in 3-D), the scalar
/// fields, and from a 3-component `velocity` array the components and the scalar field `speed`.
FrameData to_frame(const Snapshot& snapshot);

struct PvdEntry {
  double time;
  std::string file;  // relative to the .pvd
};
void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries);
std::vector<PvdEntry> read_pvd(const std::filesystem::path& path);

}  // namespace sphdrop::io
