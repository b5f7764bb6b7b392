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

/// The phases of a run, in order: reaching `initial.aspect_ratio` (incremental or impulse
/// deformation; absent otherwise), then the `time.steps` of the run itself.
enum class RunPhase { Deformation, Run };
const char* to_string(RunPhase phase);

/// Progress of a running simulation, reported after every time step of every phase. The
/// energies are those of the latest diagnostic step (every `output.energy_every`).
struct Progress {
  RunPhase phase = RunPhase::Run;
  long phase_step = 0, phase_steps = 0;  // steps of this phase so far, and their bound
  long work_done = 0, work_total = 0;    // steps of all phases so far, and their bound
  long step = 0, total_steps = 0;        // of the run phase (time.steps)
  double time = 0.0, t_end = 0.0;
  double e_kinetic = 0, e_thermal = 0, e_cohesive = 0, e_total = 0;
  /// {name: value} of every energy_terms() entry (diagnostics.h), in the reports of diagnostic
  /// steps only (null in the others, so that copying a report never allocates)
  config::json energies;
  double energy_rel_drift = 0;  // |E - E0| / max(|E0|, tiny)
  long particles = 0;
  double wall_seconds = 0;      // since this process started the run
  double steps_per_second = 0;  // of this process, over all phases
};

/// Receives frames. The render module implements it; the driver calls it every
/// `output.frame_every` steps and at the end, then `finish` once with the output directory.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual void frame(const FrameData& frame, const std::filesystem::path& out_dir) = 0;
  virtual void finish(const std::filesystem::path& out_dir) = 0;
  /// The files written since the last call, relative to out_dir ("frames/frame_00001.png"),
  /// for the run's output manifest.
  virtual std::vector<std::string> take_written() { return {}; }
  /// What `finish` has to tell the user besides success ("no movie: ffmpeg not found"); the
  /// driver puts these into run.json's "notes" and RunResult::notes.
  virtual std::vector<std::string> notes() const { return {}; }
};

struct RunHooks {
  std::function<void(const Progress&)> on_progress;  // may be empty
  /// Polled before every step of the run and after every step of the deformation phase;
  /// may be empty.
  std::function<bool()> should_stop;
  FrameSink* frames = nullptr;                       // may be null (no frames)
  int threads = 0;                                   // 0 = OpenMP default
  bool resume = false;  // continue from out_dir/checkpoint.bin when it exists
  /// The checkpoint a chained run starts from (the service resolves `initial.from_job` to the
  /// other job's checkpoint.bin); used instead of `initial.from_checkpoint` and named only as
  /// "initial.from_job" in messages, so that no server path reaches run.json or a failure.
  std::filesystem::path start_checkpoint;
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

/// `text` with every mention of `path` (absolute or as given; "path/x" reads "x") replaced by
/// `shown_as`: how messages that clients see leave server paths out.
std::string hide_path(std::string text, const std::filesystem::path& path, const std::string& shown_as);

/// Runs the configuration into `out_dir` (created). Never throws for run-time problems:
/// invalid input, numerical blow-up, I/O errors and exceptions come back as a Failed result
/// (an output that cannot be written, a full disk included, is FailureKind::Resource), with
/// messages naming files relative to `out_dir`. Writes run.json, energy.csv, particles/*.vtp,
/// particles.pvd and checkpoint.bin, and lists every file it (or the frame sink) wrote in the
/// output manifest (output_manifest.h). Stopped during the deformation phase it writes no
/// checkpoint: the next attempt starts afresh.
RunResult run_simulation(const RunConfig& config, const std::filesystem::path& out_dir,
                         const RunHooks& hooks);

}  // namespace sphdrop
