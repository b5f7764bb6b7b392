// energy.csv: one header line, then one row per diagnostic step, flushed as written so that the
// file can be read while the run goes on (RFC 4180, comma separated, %.10e values).
#pragma once

#include "core/diagnostics.h"

#include <cstdio>
#include <filesystem>

namespace sphdrop::io {

class EnergyLog {
 public:
  /// Opens `path`. With resume_after_step >= 0 the existing rows with step <= that value are
  /// kept and later rows dropped (a resumed run rewrites them); otherwise the file is replaced.
  EnergyLog(const std::filesystem::path& path, long resume_after_step);
  ~EnergyLog();
  EnergyLog(const EnergyLog&) = delete;
  EnergyLog& operator=(const EnergyLog&) = delete;

  void write(const Diagnostics& d, double wall_seconds);

 private:
  std::FILE* file_ = nullptr;
  std::filesystem::path path_;
};

}  // namespace sphdrop::io
