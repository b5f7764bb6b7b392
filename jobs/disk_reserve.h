// Room kept on the data directory's file system for the job store: a file of `bytes`
// allocated up front (posix_fallocate, so the blocks are really taken). When the disk fills up,
// a worker releases it just before it records how a job ended, so that the failure is stored
// even on a full disk, and puts it back once there is room again.
#pragma once

#include <cstdint>
#include <filesystem>
#include <mutex>

namespace sphdrop::jobs {

/// Free bytes for unprivileged writers on the file system holding `path` (or that will hold it,
/// when it does not exist yet); 0 when unknown.
std::uintmax_t free_bytes(const std::filesystem::path& path);

class DiskReserve {
 public:
  /// Tries to allocate the reserve now (see restore()); `bytes` 0 keeps none.
  DiskReserve(std::filesystem::path file, std::uintmax_t bytes);

  /// Deletes the reserve file; true when that freed its space.
  bool release();
  /// Allocates the reserve file when it is missing and there is room; true when it is held.
  bool restore();
  bool held() const;
  std::uintmax_t bytes() const { return bytes_; }

 private:
  std::filesystem::path file_;
  std::uintmax_t bytes_;
  mutable std::mutex mutex_;
  bool held_ = false;
};

}  // namespace sphdrop::jobs
