#include "jobs/job.h"

#include <chrono>
#include <ctime>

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
