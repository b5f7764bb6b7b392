// summary.csv of a sweep: one row per point with the varied values, how the run ended, its
// final diagnostics (run.json "summary") and the `sphdrop analyze` numbers (analysis.json),
// each column empty where a run has no such number (failed, still running, not analysed).
#pragma once

#include "sweep/sweep_spec.h"

#include <filesystem>
#include <string>
#include <vector>

namespace sphdrop::sweep {

/// What is known of one point's run.
struct PointResult {
  std::string run;       // the folder name (CLI) or the child's jobID (service)
  std::string status;    // successful | failed | dismissed | running | accepted | missing
  std::string message;   // failure reason or other remark
  json summary;          // run.json "summary" (null when absent)
  json analysis;         // analysis.json (null when absent)
};

/// Reads DIR/run.json and DIR/analysis.json (either may be missing). `status` comes from
/// run.json ("missing" without one); a failed run's reason from its "failure".
PointResult read_point_result(const std::filesystem::path& dir, const std::string& run_name);

/// The analysis columns: name and JSON pointer into analysis.json.
struct AnalysisColumn {
  const char* name;
  const char* pointer;
};
const std::vector<AnalysisColumn>& analysis_columns();

/// The final-diagnostics columns taken from run.json "summary".
const std::vector<std::string>& summary_columns();

/// CSV (RFC 4180 quoting, LF line ends like energy.csv): header "point,run,<varied keys>,status,<summary columns>,<analysis columns>,
/// message", one row per point in plan order (`results[i]` belongs to `plan.points[i]`).
std::string summary_csv(const SweepPlan& plan, const std::vector<PointResult>& results);

/// One CSV field, quoted when it holds a comma, quote or line break.
std::string csv_field(const std::string& text);

}  // namespace sphdrop::sweep
