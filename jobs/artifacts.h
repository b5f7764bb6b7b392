// The artifact directory of each job, DATA/jobs/<jobID>/, where run_simulation writes its
// outputs: listing with kinds and media types, and safe resolution of client-given names.
// Only what the run itself wrote is an output: files named in its output manifest
// (core/run/output_manifest.h) that are regular files with a single link, never a link to
// anything else (the job store, say). A folder without a manifest (a job run before manifests
// existed) offers its regular single-link files.
// (A shared-volume or object-store backend for several machines would replace this class.)
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sphdrop::jobs {

struct OutputEntry {
  std::string name;        // relative path with '/' separators: "particles/particles_00042.vtp"
  std::string kind;        // energy | snapshot | snapshot-index | frame | movie | checkpoint | run | other
  std::string media_type;  // text/csv, image/png, application/xml, application/json, ...
  std::uintmax_t bytes = 0;
  std::optional<long> step;  // from the NNNNN of numbered files
};

/// Media type from the file extension (csv, png, vtp, pvd, json, bin, txt, log, mp4).
std::string media_type_for(const std::filesystem::path& file);
/// True when `id` has the shape of a job ID: 32 lowercase hex digits (new_job_id), or 16 for
/// jobs stored before IDs had 128 bits.
bool is_job_id(const std::string& id);

class ArtifactStore {
 public:
  explicit ArtifactStore(std::filesystem::path jobs_root);

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path job_dir(const std::string& id) const;

  /// Every output file of the job, sorted by name; empty when the directory does not exist yet.
  /// Temporary files (*.tmp), hidden files and anything not an output (above) are left out.
  std::vector<OutputEntry> list(const std::string& id) const;

  enum class Lookup { Found, InvalidName, NotFound };
  /// Resolves a client-given relative name to an output of the job.
  /// InvalidName for absolute paths, "." / ".." / empty segments, backslashes, control bytes or
  /// hidden files; NotFound when no output has that name (nothing there, a non-regular file, a
  /// symbolic or hard link, a file the run did not write).
  Lookup resolve(const std::string& id, const std::string& name, std::filesystem::path& out) const;

  /// Bytes of every file in the job's directory (outputs, temporary and hidden files alike).
  std::uintmax_t disk_usage(const std::string& id) const;
  /// The job's own log (job_log.h).
  std::filesystem::path log_file(const std::string& id) const;
  /// Deletes the job's directory; false when something could not be removed.
  bool remove(const std::string& id) const;

 private:
  std::filesystem::path root_;
};

}  // namespace sphdrop::jobs
