#include "jobs/artifacts.h"

#include "core/run/output_manifest.h"
#include "jobs/job_log.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <set>
#include <system_error>

namespace sphdrop::jobs {

namespace fs = std::filesystem;

std::string media_type_for(const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".csv") return "text/csv";
  if (ext == ".png") return "image/png";
  if (ext == ".vtp" || ext == ".pvd") return "application/xml";
  if (ext == ".json") return "application/json";
  if (ext == ".txt" || ext == ".log") return "text/plain";
  if (ext == ".mp4") return "video/mp4";
  return "application/octet-stream";
}

bool is_job_id(const std::string& id) {
  return (id.size() == 32 || id.size() == 16) && std::all_of(id.begin(), id.end(), [](char c) {
           return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f');
         });
}

namespace {

std::string kind_of(const std::string& name) {
  const auto slash = name.find('/');
  const std::string dir = slash == std::string::npos ? "" : name.substr(0, slash);
  const std::string ext = fs::path(name).extension().string();
  if (name == "energy.csv") return "energy";
  if (name == "run.json") return "run";
  if (ext == ".pvd") return "snapshot-index";
  if (ext == ".vtp") return "snapshot";
  if (dir == "frames" && ext == ".png") return "frame";
  if (ext == ".mp4") return "movie";
  if (ext == ".bin" && name.rfind("checkpoint", 0) == 0) return "checkpoint";
  return "other";
}

// The step number of "particles_00042.vtp", "frame_00042.png", "checkpoint_00001000.bin".
std::optional<long> step_of(const std::string& name) {
  const std::string stem = fs::path(name).stem().string();
  const auto us = stem.rfind('_');
  if (us == std::string::npos || us + 1 == stem.size()) return std::nullopt;
  long v = 0;
  for (size_t i = us + 1; i < stem.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(stem[i])) || v > 100000000000L) return std::nullopt;
    v = v * 10 + (stem[i] - '0');
  }
  return v;
}

bool hidden_or_temporary(const fs::path& p) {
  const std::string n = p.filename().string();
  return n.empty() || n[0] == '.' || p.extension() == ".tmp";
}

/// A regular file with exactly one link (not a symbolic link, not a second name of a file).
bool single_regular_file(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && st.st_nlink == 1;
}

/// Which names of the job's folder the run wrote: its manifest, or none (no restriction) for a
/// folder without one.
std::optional<std::set<std::string>> written_names(const fs::path& dir) {
  if (!OutputManifest::exists(dir)) return std::nullopt;
  return OutputManifest::read(dir);
}

}  // namespace

ArtifactStore::ArtifactStore(fs::path jobs_root) : root_(std::move(jobs_root)) {}

fs::path ArtifactStore::job_dir(const std::string& id) const { return root_ / id; }

std::vector<OutputEntry> ArtifactStore::list(const std::string& id) const {
  std::vector<OutputEntry> out;
  if (!is_job_id(id)) return out;
  const fs::path dir = job_dir(id);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  const auto written = written_names(dir);
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    if (hidden_or_temporary(p)) {
      if (it->is_directory(ec)) it.disable_recursion_pending();
      continue;
    }
    if (it->is_symlink(ec) || !single_regular_file(p)) continue;
    OutputEntry e;
    e.name = p.lexically_relative(dir).generic_string();
    if (written && !written->count(e.name)) continue;
    e.kind = kind_of(e.name);
    e.media_type = media_type_for(p);
    e.bytes = it->file_size(ec);
    if (ec) {  // vanished while listing (a checkpoint being replaced)
      ec.clear();
      continue;
    }
    if (e.kind == "snapshot" || e.kind == "frame" || e.kind == "checkpoint") e.step = step_of(e.name);
    out.push_back(std::move(e));
  }
  std::sort(out.begin(), out.end(),
            [](const OutputEntry& a, const OutputEntry& b) { return a.name < b.name; });
  return out;
}

ArtifactStore::Lookup ArtifactStore::resolve(const std::string& id, const std::string& name,
                                             fs::path& out) const {
  if (!is_job_id(id)) return Lookup::NotFound;
  if (name.empty() || name.size() > 512 || name.front() == '/') return Lookup::InvalidName;
  size_t start = 0;
  while (start <= name.size()) {
    const size_t end = std::min(name.find('/', start), name.size());
    const std::string seg = name.substr(start, end - start);
    if (seg.empty() || seg == "." || seg == ".." || seg[0] == '.') return Lookup::InvalidName;
    for (unsigned char c : seg)
      if (c < 0x20 || c == 0x7f || c == '\\') return Lookup::InvalidName;
    start = end + 1;
  }
  const fs::path dir = job_dir(id);
  const fs::path candidate = dir / fs::path(name);
  std::error_code ec;
  if (!single_regular_file(candidate) || hidden_or_temporary(candidate)) return Lookup::NotFound;
  if (const auto written = written_names(dir); written && !written->count(name)) return Lookup::NotFound;
  // Belt and braces: the real path must still lie inside the job directory (a linked folder).
  const fs::path real = fs::canonical(candidate, ec);
  if (ec) return Lookup::NotFound;
  const fs::path real_dir = fs::canonical(dir, ec);
  if (ec) return Lookup::NotFound;
  auto rel = real.lexically_relative(real_dir);
  if (rel.empty() || *rel.begin() == "..") return Lookup::NotFound;
  out = real;
  return Lookup::Found;
}

std::uintmax_t ArtifactStore::disk_usage(const std::string& id) const {
  std::uintmax_t total = 0;
  if (!is_job_id(id)) return total;
  std::error_code ec;
  fs::recursive_directory_iterator it(job_dir(id), fs::directory_options::skip_permission_denied, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    struct stat st {};
    if (::lstat(it->path().c_str(), &st) == 0 && S_ISREG(st.st_mode))
      total += static_cast<std::uintmax_t>(st.st_blocks) * 512;
  }
  return total;
}

fs::path ArtifactStore::log_file(const std::string& id) const { return job_dir(id) / JobLog::kFileName; }

bool ArtifactStore::remove(const std::string& id) const {
  if (!is_job_id(id)) return false;
  std::error_code ec;
  fs::remove_all(job_dir(id), ec);
  return !ec;
}

}  // namespace sphdrop::jobs
