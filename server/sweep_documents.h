// The documents of the sph-drop-sweep process: its summary and description, a sweep's status
// aggregated from its children (progress, counts by status, the children with links), and its
// results (summary.csv, the combined sheet, the children).
#pragma once

#include "jobs/artifacts.h"
#include "jobs/job.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace sphdrop::server {

using nlohmann::json;

json sweep_process_summary(const std::string& base);
/// Inputs: `base` (the run configuration schema), `points` and `vary`.
json sweep_process_description(const std::string& base, const json& run_schema);

/// Adds to a sweep's statusInfo: while the sweep waits for its children, status "running"
/// once one of them started, progress their mean (final ones count 100), a message with the
/// counts; wall_seconds summed over the children; always a "sweep" member {points, counts, children: [{jobID, point, label, status,
/// progress, href}]} and links (rel "item") to the children.
void add_sweep_status(json& status, const jobs::JobRecord& sweep,
                      const std::vector<jobs::JobRecord>& children, const std::string& base);

/// The results of a successful sweep: summary.csv, sheet.png, sweep.json and the children.
json sweep_results_document(const jobs::JobRecord& sweep, const std::vector<jobs::OutputEntry>& outputs,
                            const std::vector<jobs::JobRecord>& children, const std::string& base);

}  // namespace sphdrop::server
