#include "core/run/work_estimate.h"

#include "core/deformation.h"
#include "core/diagnostics.h"

#include <algorithm>
#include <cmath>

namespace sphdrop {

namespace {

/// Outputs written at step 0, every `every` steps and at the last step (0: first and last).
long outputs_on_grid(long steps, long every) {
  if (every <= 0) return steps > 0 ? 2 : 1;
  return 1 + steps / every + (steps % every != 0 ? 1 : 0);
}

// One %.17g number and its separator is at most 25 bytes; a snapshot holds 3 coordinates,
// 3 velocity components and 7 scalars per particle as such numbers, plus the id, the
// connectivity and the offset as integers (vtp.cpp).
constexpr double kSnapshotBytesPerParticle = 13 * 25.0 + 3 * 12.0;
constexpr double kSnapshotHeaderBytes = 4096;
constexpr double kPvdBytesPerEntry = 96;
// A checkpoint holds x, v, acc (D doubles each), U, m, id and dU/dt per particle, plus the
// configuration document and a header (checkpoint.cpp).
constexpr double kCheckpointHeaderBytes = 16384;
// run.json, energy.png, shape.png, frames/view.json.
constexpr double kFixedBytes = 1 << 20;

double snapshot_bytes(long particles) {
  return kSnapshotHeaderBytes + kSnapshotBytesPerParticle * static_cast<double>(particles);
}

double checkpoint_bytes(int dimension, long particles) {
  return kCheckpointHeaderBytes + (3.0 * dimension + 5.0) * 8.0 * static_cast<double>(particles);
}

/// Data units across the drop's initial shape along its long axis.
double drop_extent(const RunConfig& c, long particles) {
  double side = 0;
  for (int n : c.initial.lattice) side = std::max(side, static_cast<double>(n));
  if (c.particle_count() != particles)  // a chained job: the parent's drop
    side = std::pow(static_cast<double>(std::max(particles, 1L)), 1.0 / c.physics.dimension);
  return std::max(side - 1.0, 1.0) * c.initial.spacing * std::sqrt(c.initial.aspect_ratio);
}

}  // namespace

long deformation_steps(const InitialOptions& initial) {
  if (!(initial.aspect_ratio > 1.0)) return 0;
  switch (initial.deformation) {
    case DeformationMethod::Instant: return 0;
    case DeformationMethod::Incremental:
      return static_cast<long>(initial.deformation_increments) * initial.deformation_relax_steps;
    case DeformationMethod::Impulse: return kImpulseMaxSteps;
  }
  return 0;
}

WorkEstimate estimate_work(const RunConfig& c, long particles, double extent) {
  WorkEstimate w;
  const auto& o = c.output;
  w.deformation_steps = deformation_steps(c.initial);
  w.run_steps = c.steps;

  w.snapshots = outputs_on_grid(c.steps, o.snapshot_every);
  w.snapshot_bytes = static_cast<double>(w.snapshots) * (snapshot_bytes(particles) + kPvdBytesPerEntry);

  // checkpoint.bin and its temporary copy while it is replaced; numbered copies when kept
  w.checkpoint_files = 2 + (o.keep_checkpoints ? outputs_on_grid(c.steps, o.checkpoint_every) - 1 : 0);
  w.checkpoint_bytes = static_cast<double>(w.checkpoint_files) *
                       checkpoint_bytes(c.physics.dimension, particles);

  w.energy_rows = 1 + outputs_on_grid(c.steps, o.energy_every);
  w.energy_bytes = static_cast<double>(w.energy_rows) *
                   (18.0 * static_cast<double>(diagnostic_columns().size()) + 16.0);

  if (o.frames) {
    w.frames = outputs_on_grid(c.steps, o.frame_every);
    w.frame_pixels = static_cast<double>(o.frame.width) * o.frame.height;
    const double radius = o.frame.particle_radius > 0 ? o.frame.particle_radius : 0.4 * c.initial.spacing;
    double view = extent > 0 ? extent : drop_extent(c, particles);
    if (o.frame.view) view = std::max((*o.frame.view)[1] - (*o.frame.view)[0], (*o.frame.view)[3] - (*o.frame.view)[2]);
    else view += 2 * radius;  // the fitted view keeps whole discs inside
    const double scale = std::min(o.frame.width, o.frame.height) / std::max(view, 1e-12);
    const double r_px = std::max(0.5, radius * scale);
    w.disc_pixels = std::min(M_PI * r_px * r_px, w.frame_pixels);
    w.frame_paint_pixels = w.frame_pixels + static_cast<double>(particles) * w.disc_pixels;
    w.frame_bytes = static_cast<double>(w.frames) * w.frame_pixels * kPngBytesPerPixel;
  }
  w.frame_bytes += kFixedBytes;
  return w;
}

}  // namespace sphdrop
