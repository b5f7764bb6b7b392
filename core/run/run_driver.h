// Runs one simulation from a run configuration into an output directory: the single code path
// shared by `sphdrop run` and the service's workers.
#pragma once

#include "core/config/run_config.h"
#include "core/run/frame_data.h"

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace sphdrop {

/// Progress of a running simulation, reported every diagnostic step.
struct Progress {
  long step = 0, total_steps = 0;
  double time = 0.0, t_end = 0.0;
  double e_kinetic = 0, e_thermal = 0, e_cohesive = 0, e_total = 0;
  config::json energies;        // {name: value} of every energy_terms() entry (diagnostics.h)
  double energy_rel_drift = 0;  // |E - E0| / max(|E0|, tiny)
  long particles = 0;
  double wall_seconds = 0;      // since this process started the run
  double steps_per_second = 0;
};

/// Receives frames. The render module implements it; the driver calls it every
/// `output.frame_every` steps and at the end, then `finish` once with the output directory.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void frame(const FrameData& frame, const std::filesystem::path& out_dir) = 0;
  virtual void finish(const std::filesystem::path& out_dir) = 0;
  /// What `finish` has to tell the user besides success ("no movie: ffmpeg not found"); the
  /// driver puts these into run.json's "notes" and RunResult::notes.
  virtual std::vector<std::string> notes() const { return {}; }
};

struct RunHooks {
  std::function<void(const Progress&)> on_progress;  // may be empty
  std::function<bool()> should_stop;                 // polled every step; may be empty
  FrameSink* frames = nullptr;                       // may be null (no frames)
  int threads = 0;                                   // 0 = OpenMP default
  bool resume = false;  // continue from out_dir/checkpoint.bin when it exists
};

enum class RunStatus { Completed, Stopped, Failed };

/// Why a run failed, in the service's vocabulary.
enum class FailureKind { Input, Numerical, Resource, Timeout, Internal };
const char* to_string(FailureKind kind);

struct RunResult {
  RunStatus status = RunStatus::Completed;
  FailureKind failure_kind = FailureKind::Internal;
  std::string message;  // failure reason, or the summary line when completed
  std::vector<std::string> notes;  // remarks of the outputs (the frame sink's notes)
  long steps_done = 0;
  double time = 0.0;
  double wall_seconds = 0.0;
};

/// Runs the configuration into `out_dir` (created). Never throws for run-time problems:
/// invalid input, numerical blow-up, I/O errors and exceptions come back as a Failed result.
/// Writes run.json, energy.csv, particles/*.vtp, particles.pvd and checkpoint.bin.
RunResult run_simulation(const RunConfig& config, const std::filesystem::path& out_dir,
                         const RunHooks& hooks);

}  // namespace sphdrop
