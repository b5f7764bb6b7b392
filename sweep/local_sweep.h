// `sphdrop sweep`: the points of a sweep run on the local cores, `jobs` at a time (each an
// ordinary run_simulation into OUT/<point>/ with frames and movie), then analysed, then
// OUT/summary.csv and OUT/sheet.png. A point whose folder already holds a successful run of the
// same configuration is reused, so an interrupted sweep continues where it stopped.
#pragma once

#include "sweep/summary.h"
#include "sweep/sweep_spec.h"

#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace sphdrop::sweep {

/// Live state of one point, for progress displays.
struct PointState {
  std::string name;                 // the point's folder name, "p01"
  std::string status = "accepted";  // accepted | running | successful | failed | reused
  int percent = 0;
  std::string message;
};

struct LocalSweepOptions {
  std::filesystem::path out;
  int jobs = 0;               // points at a time; 0 = the machine's cores
  int threads_per_point = 1;  // OpenMP threads of each run
  /// Writes analysis.json into a finished run's folder (the app runs `sphdrop analyze`); may
  /// be empty. Returns an error text, empty on success.
  std::function<std::string(const std::filesystem::path&)> analyze;
  /// Called about once a second from the calling thread with every point's state.
  std::function<void(const std::vector<PointState>&)> on_tick;
  /// Called from a worker thread when a point ends (serialised).
  std::function<void(const SweepPoint&, const PointState&)> on_point_done;
};

struct LocalSweepResult {
  std::vector<PointResult> results;  // in plan order
  int successful = 0, failed = 0;
  std::filesystem::path summary, sheet;
  std::string sheet_problem;  // why there is no sheet (empty when there is one)
  double wall_seconds = 0;
};

/// Runs the plan; `document` (the sweep as given) is recorded in OUT/sweep.json. Throws
/// std::runtime_error when OUT cannot be created; a point's failure is a failed row, not an
/// exception.
LocalSweepResult run_local_sweep(const SweepPlan& plan, const json& document,
                                 const LocalSweepOptions& options);

}  // namespace sphdrop::sweep
