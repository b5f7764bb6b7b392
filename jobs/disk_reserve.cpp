#include "jobs/disk_reserve.h"

#include <fcntl.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <system_error>

namespace sphdrop::jobs {

namespace fs = std::filesystem;

std::uintmax_t free_bytes(const fs::path& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  while (!p.empty() && !fs::exists(p, ec) && p.has_parent_path() && p.parent_path() != p)
    p = p.parent_path();  // a folder not made yet: the file system it will be on
  struct statvfs st {};
  if (::statvfs(p.c_str(), &st) != 0) return 0;
  return static_cast<std::uintmax_t>(st.f_bavail) * st.f_frsize;
}

DiskReserve::DiskReserve(fs::path file, std::uintmax_t bytes) : file_(std::move(file)), bytes_(bytes) {
  restore();
}

bool DiskReserve::release() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!held_) return false;
  std::error_code ec;
  fs::remove(file_, ec);
  held_ = false;
  return !ec;
}

bool DiskReserve::restore() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (held_ || bytes_ == 0) return held_;
  const int fd = ::open(file_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0600);
  if (fd < 0) return false;
  const int err = ::posix_fallocate(fd, 0, static_cast<off_t>(bytes_));
  const bool synced = err == 0 && ::fsync(fd) == 0;
  ::close(fd);
  if (!synced) {
    std::error_code ec;
    fs::remove(file_, ec);  // a partial reserve would only take space nobody can count on
    return false;
  }
  held_ = true;
  return true;
}

bool DiskReserve::held() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return held_;
}

}  // namespace sphdrop::jobs
