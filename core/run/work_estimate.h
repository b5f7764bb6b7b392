// What a run configuration will cost before it runs: every time step of every phase (the
// deformation that reaches `initial.aspect_ratio` included), the bytes of its outputs and the
// pixels its frames paint. The service refuses submissions over its limits with these figures;
// the counts follow what run_simulation writes (run_driver.cpp), the byte sizes are upper
// bounds of the ASCII and binary formats (io/vtp.cpp, io/checkpoint.cpp, io/energy_log.cpp)
// except PNG frames, whose compressed size is estimated (kPngBytesPerPixel).
#pragma once

#include "core/config/run_config.h"

namespace sphdrop {

/// Frames compress to 0.05-0.1 bytes per pixel (800x800 paper style ~60 KB, 2048x2048 field
/// style ~200 KB); the estimate allows 0.25.
inline constexpr double kPngBytesPerPixel = 0.25;

struct WorkEstimate {
  long deformation_steps = 0;  // upper bound (the impulse search stops early when it can)
  long run_steps = 0;          // time.steps
  long total_steps() const { return deformation_steps + run_steps; }

  long snapshots = 0, frames = 0, checkpoint_files = 0, energy_rows = 0;
  double snapshot_bytes = 0, checkpoint_bytes = 0, frame_bytes = 0, energy_bytes = 0;
  double output_bytes() const { return snapshot_bytes + checkpoint_bytes + frame_bytes + energy_bytes; }

  double frame_pixels = 0;        // width x height of one frame
  double disc_pixels = 0;         // pixels one particle's disc covers (clipped to the frame)
  double frame_paint_pixels = 0;  // one frame: the canvas plus every disc
  double render_pixels() const { return frames * frame_paint_pixels; }
};

/// The estimate for `config` run with `particles` particles (the lattice's count, or the
/// parent's for a chained job) of a drop whose initial extent is `extent` data units across
/// (0: from the lattice).
WorkEstimate estimate_work(const RunConfig& config, long particles, double extent = 0);

/// Time steps of the deformation phase (0 when aspect_ratio is 1): instant 0, incremental
/// increments x relax_steps, impulse at most kImpulseMaxSteps.
long deformation_steps(const InitialOptions& initial);

}  // namespace sphdrop
