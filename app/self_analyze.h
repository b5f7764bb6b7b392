// `sphdrop analyze DIR --quiet` run by this same executable as a child process: how `sphdrop
// sweep` and the service's sweeps get each point's analysis.json without linking the analysis
// command into their libraries.
#pragma once

#include <filesystem>
#include <string>

namespace sphdrop::cli {

/// Writes DIR/analysis.json; returns an error text (empty on success).
std::string analyze_with_self(const std::filesystem::path& dir);

}  // namespace sphdrop::cli
