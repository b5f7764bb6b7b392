// Exact binary checkpoints: everything the time loop needs to continue bit-identically
// (positions, velocities, internal energies, masses, ids, the rates of the kick-drift-kick
// integrator and the smoothing lengths the neighbour list is built from), the clock, the
// initial total energy and the configuration that produced it.
//
// Layout (little-endian host order): magic "SPHDROPCKPT\0" + u32 version (2), i32 dimension,
// u64 N, i64 step, f64 time, f64 E0, u64 length + configuration JSON, then N*D x, N*D v, N U,
// N m, N id (i64), N*D acc, N dUdt, N h, and a u64 FNV-1a checksum of everything before it.
// Version 1 files (without h) are read with h = 0.
#pragma once

#include "core/particles.h"

#include <filesystem>
#include <string>
#include <string_view>

namespace sphdrop {

template <int D>
struct Checkpoint {
  Particles<D> particles;
  long step = 0;
  double time = 0.0;
  double initial_energy = 0.0;
  std::string config_json;
};

/// A checkpoint's contents where they already are (a running Simulation's state), for writing
/// without a copy.
template <int D>
struct CheckpointView {
  const Particles<D>& particles;
  long step = 0;
  double time = 0.0;
  double initial_energy = 0.0;
  std::string_view config_json;
};

/// Writes atomically (temporary file, fsync, rename): a crash never leaves a torn checkpoint.
/// The bytes stream into the temporary file; nothing of the size of the state is allocated.
template <int D>
void write_checkpoint(const std::filesystem::path& path, const CheckpointView<D>& c);
template <int D>
void write_checkpoint(const std::filesystem::path& path, const Checkpoint<D>& c);

/// Reads a checkpoint; throws std::runtime_error naming the file and the fault (missing,
/// truncated, wrong dimension, bad checksum).
template <int D>
Checkpoint<D> read_checkpoint(const std::filesystem::path& path);

/// The dimension stored in a checkpoint file (throws like read_checkpoint).
int checkpoint_dimension(const std::filesystem::path& path);

}  // namespace sphdrop
