#include "jobs/job_log.h"

#include <cstdio>
#include <deque>
#include <fstream>
#include <system_error>

namespace sphdrop::jobs {

namespace fs = std::filesystem;

JobLog::JobLog(fs::path file, std::uintmax_t max_bytes, Millis progress_every_ms)
    : file_(std::move(file)), max_bytes_(max_bytes), progress_every_ms_(progress_every_ms) {
  std::error_code ec;
  const auto size = fs::file_size(file_, ec);
  if (!ec) bytes_ = size;  // a later attempt appends
}

void JobLog::event(const std::string& text) {
  std::lock_guard<std::mutex> lock(mutex_);
  append(text);
}

void JobLog::progress(const std::string& text) {
  std::lock_guard<std::mutex> lock(mutex_);
  const Millis now = now_ms();
  if (last_progress_ != 0 && now - last_progress_ < progress_every_ms_) return;
  last_progress_ = now;
  if (bytes_ >= max_bytes_) {
    if (!progress_capped_) append("progress lines end here: the log reached " + std::to_string(max_bytes_) + " bytes");
    progress_capped_ = true;
    return;
  }
  append(text);
}

void JobLog::append(const std::string& text) {
  std::string line = format_time(now_ms()) + " ";
  for (char c : text) line += (c == '\n' || c == '\r') ? ' ' : c;
  line += '\n';
  std::error_code ec;
  fs::create_directories(file_.parent_path(), ec);
  std::FILE* f = std::fopen(file_.c_str(), "a");
  if (!f) return;
  if (std::fputs(line.c_str(), f) >= 0) bytes_ += line.size();
  std::fclose(f);
}

std::string JobLog::tail(const fs::path& file, std::size_t max_lines) {
  std::ifstream in(file, std::ios::binary);
  std::deque<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    lines.push_back(std::move(l));
    if (max_lines > 0 && lines.size() > max_lines) lines.pop_front();
  }
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

}  // namespace sphdrop::jobs
