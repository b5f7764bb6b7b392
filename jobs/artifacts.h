// The artifact directory of each job, DATA/jobs/<jobID>/, where run_simulation writes its
// outputs: listing with kinds and media types, and safe resolution of client-given names.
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
/// True when `id` has the shape of a job ID (16 lowercase hex digits).
bool is_job_id(const std::string& id);

class ArtifactStore {
 public:
  explicit ArtifactStore(std::filesystem::path jobs_root);

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path job_dir(const std::string& id) const;

  /// Every output file of the job, sorted by name; empty when the directory does not exist yet.
  /// Temporary files (*.tmp) and hidden files are left out.
  std::vector<OutputEntry> list(const std::string& id) const;

  enum class Lookup { Found, InvalidName, NotFound };
  /// Resolves a client-given relative name to a regular file inside the job's directory.
  /// InvalidName for absolute paths, "." / ".." / empty segments, backslashes, control bytes or
  /// hidden files; NotFound when nothing (or a non-regular file, or a link out) is there.
  Lookup resolve(const std::string& id, const std::string& name, std::filesystem::path& out) const;

 private:
  std::filesystem::path root_;
};

}  // namespace sphdrop::jobs
