// Helpers of the sweep tests: scratch folders, a CSV reader (RFC 4180 quotes), tiny runs.
#pragma once

#include "core/config/schema.h"

#include <filesystem>
#include <string>
#include <vector>

namespace sphdrop::test {

/// A fresh folder under the build tree's tests/sweep/tmp, left for inspection afterwards.
struct Scratch {
  explicit Scratch(const std::string& name);
  std::filesystem::path path;
};

/// Rows of fields; quoted fields may hold commas, quotes ("") and line breaks.
std::vector<std::vector<std::string>> parse_csv(const std::string& text);

/// A run configuration that takes a fraction of a second: 36 particles, `steps` steps, small
/// frames every 10 steps, snapshots at start and end.
config::json tiny_run(int steps = 30);

}  // namespace sphdrop::test
