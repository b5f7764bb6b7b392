#include "jobs/output_archive.h"

#include <zip.h>

#include <memory>
#include <stdexcept>

namespace sphdrop::jobs {
namespace fs = std::filesystem;

namespace {

bool already_compressed(const std::string& name) {
  const std::string ext = fs::path(name).extension().string();
  return ext == ".png" || ext == ".mp4" || ext == ".zip";
}

std::string zip_error_text(zip_t* z) {
  const char* s = zip_strerror(z);
  return s ? s : "unknown libzip error";
}

/// Closes (or discards) the archive when it goes out of scope.
struct Archive {
  zip_t* z = nullptr;
  ~Archive() {
    if (z) zip_discard(z);
  }
};

}  // namespace

ArchiveResult write_outputs_zip(const ArtifactStore& artifacts, const std::string& job_id,
                                const fs::path& out, std::uintmax_t max_input_bytes) {
  ArchiveResult result;
  const auto entries = artifacts.list(job_id);
  for (const auto& e : entries) result.input_bytes += e.bytes;
  result.files = entries.size();
  if (entries.empty()) {
    result.outcome = ArchiveResult::Outcome::Empty;
    return result;
  }
  if (result.input_bytes > max_input_bytes) {
    result.outcome = ArchiveResult::Outcome::TooLarge;
    return result;
  }
  int error = 0;
  Archive archive;
  archive.z = zip_open(out.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  if (!archive.z) throw std::runtime_error("outputs.zip: cannot create the archive (libzip error " + std::to_string(error) + ")");
  const fs::path dir = artifacts.job_dir(job_id);
  for (const auto& e : entries) {
    // the length listed, not what the file has grown to since: a running job's energy.csv
    zip_source_t* src = zip_source_file(archive.z, (dir / e.name).c_str(), 0, static_cast<zip_int64_t>(e.bytes));
    if (!src) throw std::runtime_error("outputs.zip: " + e.name + ": " + zip_error_text(archive.z));
    const zip_int64_t index = zip_file_add(archive.z, e.name.c_str(), src, ZIP_FL_ENC_UTF_8);
    if (index < 0) {
      zip_source_free(src);
      throw std::runtime_error("outputs.zip: " + e.name + ": " + zip_error_text(archive.z));
    }
    zip_set_file_compression(archive.z, static_cast<zip_uint64_t>(index),
                             already_compressed(e.name) ? ZIP_CM_STORE : ZIP_CM_DEFLATE, 1);
  }
  if (zip_close(archive.z) != 0) throw std::runtime_error("outputs.zip: " + zip_error_text(archive.z));
  archive.z = nullptr;
  result.file = out;
  return result;
}

}  // namespace sphdrop::jobs
