// A finished (or running) run's output folder as the render commands see it: the configuration
// from run.json and the particle snapshots listed in particles.pvd.
#pragma once

#include "core/config/run_config.h"
#include "core/config/schema.h"
#include "core/io/vtp.h"
#include "core/run/frame_data.h"

#include <filesystem>
#include <string>
#include <vector>

namespace sphdrop::render {

class RunDirectory {
 public:
  /// Reads DIR/run.json and DIR/particles.pvd. Throws std::runtime_error naming the folder and
  /// what is missing (not a folder, no run.json, run.json without "config", no snapshots).
  static RunDirectory open(const std::filesystem::path& dir);

  const std::filesystem::path& path() const { return dir_; }
  /// The normalised configuration the run was made with (run.json "config").
  const config::json& config() const { return config_; }
  /// Snapshots in time order (times as listed in the .pvd).
  const std::vector<io::PvdEntry>& snapshots() const { return snapshots_; }

  /// Index of the snapshot whose time is nearest `time` (the earlier on a tie).
  size_t nearest(double time) const;
  /// Reads snapshot `index` (std::runtime_error naming the file on a bad one).
  FrameData load(size_t index) const;

 private:
  std::filesystem::path dir_;
  config::json config_;
  std::vector<io::PvdEntry> snapshots_;
};

/// The run's configuration with `--set` overrides, validated by the schema. Only
/// output.frame.* keys may be overridden (the simulation is not rerun): anything else, an
/// unknown key or a bad value throws config::ConfigError naming the key.
RunConfig frame_config(const RunDirectory& run, const std::vector<std::string>& overrides);

}  // namespace sphdrop::render
