// The sph-drop-sweep process's own work, once every child of a sweep is final (the store makes
// a sweep claimable only then): analyse the successful children, write the sweep's
// summary.csv, sweep.json and the combined sheet, and finish the sweep (successful when at
// least one point succeeded). Runs on its own thread, never on an HTTP or simulation thread.
#pragma once

#include "jobs/artifacts.h"
#include "jobs/job_store.h"
#include "sweep/sweep_spec.h"

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace sphdrop::jobs {

/// What the assembler cannot do itself (render/ and the executable are above jobs/).
struct SweepHooks {
  /// Writes analysis.json into a finished run folder; returns an error text, empty on success.
  std::function<std::string(const std::filesystem::path& run_dir)> analyze;
  /// Draws the combined sheet of `runs` (one per point, in plan order; an empty path for a
  /// point without snapshots) into `out`; throws on failure.
  std::function<void(const sweep::SweepPlan& plan, const std::vector<std::filesystem::path>& runs,
                     const std::filesystem::path& out)>
      draw_sheet;
};

struct SweepAssemblerOptions {
  Millis lease_ms = 60'000;
  Millis poll_ms = 500;  // how often a sweep whose children all ended is looked for
  std::string node = "local";
};

/// The sweep's record of its points, [{name, label, values, job}] (empty for another job).
const json& sweep_points(const JobRecord& sweep);

/// The children of a sweep in point order, as stored now (at most `max` are looked up).
std::vector<JobRecord> sweep_children(JobStore& store, const JobRecord& sweep, int max);

/// The sweep's plan rebuilt from its record, each point's configuration from its child.
sweep::SweepPlan plan_of(const JobRecord& sweep, const std::vector<JobRecord>& children);

class SweepAssembler {
 public:
  SweepAssembler(JobStore& store, const ArtifactStore& artifacts, SweepHooks hooks,
                 SweepAssemblerOptions options = {});
  ~SweepAssembler();
  SweepAssembler(const SweepAssembler&) = delete;
  SweepAssembler& operator=(const SweepAssembler&) = delete;

  void start();
  void wake();
  /// Stops after the sweep in hand (if any); idempotent.
  void shutdown();

  /// Assembles one claimed sweep (public for tests): writes its outputs and finishes it.
  void assemble(const JobRecord& sweep);

 private:
  void loop();

  JobStore& store_;
  const ArtifactStore& artifacts_;
  SweepHooks hooks_;
  SweepAssemblerOptions options_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::uint64_t wakeups_ = 0;
  std::thread thread_;
};

}  // namespace sphdrop::jobs
