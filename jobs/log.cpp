#include "jobs/log.h"

#include "jobs/job.h"

#include <cstdio>
#include <mutex>

namespace sphdrop::jobs {

namespace {
std::mutex& log_mutex() {
  static std::mutex m;
  return m;
}
std::function<void(const std::string&)>& log_sink() {
  static std::function<void(const std::string&)> sink;
  return sink;
}
}  // namespace

void log_line(const std::string& component, const std::string& text) {
  const Millis t = now_ms();
  char ms[8];
  std::snprintf(ms, sizeof ms, ".%03d", static_cast<int>(t % 1000));
  std::string stamp = format_time(t);
  stamp.insert(stamp.size() - 1, ms);  // 2025-01-01T10:00:00.123Z
  std::string line = stamp + " " + component + " " + text;
  std::lock_guard<std::mutex> lock(log_mutex());
  if (log_sink()) {
    log_sink()(line);
  } else {
    line += '\n';
    std::fwrite(line.data(), 1, line.size(), stderr);
    std::fflush(stderr);
  }
}

void set_log_sink(std::function<void(const std::string&)> sink) {
  std::lock_guard<std::mutex> lock(log_mutex());
  log_sink() = std::move(sink);
}

}  // namespace sphdrop::jobs
