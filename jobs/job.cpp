#include "jobs/job.h"

#include <sys/random.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <system_error>

namespace sphdrop::jobs {

Millis now_ms() {
  using namespace std::chrono;
  return duration_cast<milliseconds>(system_clock::now().time_since_epoch()).count();
}

std::string format_time(Millis t) {
  const std::time_t secs = static_cast<std::time_t>(t / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string format_bytes(double n) {
  char buf[64];
  if (n >= 1024.0 * 1024 * 1024) std::snprintf(buf, sizeof buf, "%.3g GiB", n / (1024.0 * 1024 * 1024));
  else if (n >= 1024.0 * 1024) std::snprintf(buf, sizeof buf, "%.3g MiB", n / (1024.0 * 1024));
  else std::snprintf(buf, sizeof buf, "%.0f bytes", n);
  return buf;
}

std::string new_job_id() {
  unsigned char bytes[16];
  std::size_t have = 0;
  while (have < sizeof bytes) {
    const ssize_t n = ::getrandom(bytes + have, sizeof bytes - have, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::system_error(errno, std::generic_category(), "getrandom");
    }
    have += static_cast<std::size_t>(n);
  }
  char hex[2 * sizeof bytes + 1];
  for (std::size_t i = 0; i < sizeof bytes; ++i) std::snprintf(hex + 2 * i, 3, "%02x", bytes[i]);
  return hex;
}

const char* to_string(JobStatus s) {
  switch (s) {
    case JobStatus::Accepted: return "accepted";
    case JobStatus::Running: return "running";
    case JobStatus::Successful: return "successful";
    case JobStatus::Failed: return "failed";
    case JobStatus::Dismissed: return "dismissed";
  }
  return "failed";
}

std::optional<JobStatus> parse_status(std::string_view s) {
  for (auto st : {JobStatus::Accepted, JobStatus::Running, JobStatus::Successful, JobStatus::Failed,
                  JobStatus::Dismissed})
    if (s == to_string(st)) return st;
  return std::nullopt;
}

}  // namespace sphdrop::jobs
