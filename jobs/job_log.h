// The log of one job, DATA/jobs/<jobID>/.job.log (hidden, so not one of its outputs; the API
// serves it as /jobs/{id}/log): one line per event, "<UTC time> <text>": each attempt, the
// progress of every phase (at most one line per `progress_every_ms`), warnings, and how the
// run ended with its failure reason. Progress lines stop at `max_bytes` (one line says so);
// the other lines are always written.
#pragma once

#include "jobs/job.h"

#include <filesystem>
#include <mutex>
#include <string>

namespace sphdrop::jobs {

class JobLog {
 public:
  static constexpr const char* kFileName = ".job.log";

  explicit JobLog(std::filesystem::path file, std::uintmax_t max_bytes = 1 << 20,
                  Millis progress_every_ms = 10'000);

  /// An event line: attempts, warnings, the end of the run. Never throws (a log line that
  /// cannot be written, on a full disk, is dropped).
  void event(const std::string& text);
  /// A progress line, written when the last one is older than progress_every_ms.
  void progress(const std::string& text);

  /// The last `max_lines` lines of the log at `file` (all of it when 0); empty when missing.
  static std::string tail(const std::filesystem::path& file, std::size_t max_lines);

 private:
  void append(const std::string& text);

  std::filesystem::path file_;
  std::uintmax_t max_bytes_;
  Millis progress_every_ms_;
  std::mutex mutex_;
  std::uintmax_t bytes_ = 0;
  Millis last_progress_ = 0;
  bool progress_capped_ = false;
};

}  // namespace sphdrop::jobs
