// outputs.zip: every output file of a job in one ZIP archive (libzip), for one download.
// Already-compressed files (PNG, MP4) are stored, the rest deflated. Built into a hidden
// temporary file that the caller streams and removes.
#pragma once

#include "jobs/artifacts.h"

#include <cstdint>
#include <filesystem>
#include <string>

namespace sphdrop::jobs {

struct ArchiveResult {
  enum class Outcome { Written, TooLarge, Empty };
  Outcome outcome = Outcome::Written;
  std::filesystem::path file;  // Written: the archive (the caller removes it)
  std::uintmax_t input_bytes = 0;  // sum of the files' sizes
  std::size_t files = 0;
};

/// Writes the job's outputs (ArtifactStore::list) into `out`; TooLarge (nothing written) when
/// they hold more than `max_input_bytes`; Empty when the job has no output yet. Entries are
/// named as in the listing ("frames/frame_00003.png"). Throws std::runtime_error when the
/// archive cannot be written.
ArchiveResult write_outputs_zip(const ArtifactStore& artifacts, const std::string& job_id,
                                const std::filesystem::path& out, std::uintmax_t max_input_bytes);

}  // namespace sphdrop::jobs
