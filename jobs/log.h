// One-line log records on stderr (or a sink set by tests): "<UTC time> <component> <text>".
// The service writes one per HTTP request and one per job state change. Never pass secrets.
#pragma once

#include <functional>
#include <string>

namespace sphdrop::jobs {

void log_line(const std::string& component, const std::string& text);
/// Replaces the destination (empty function: back to stderr). Thread-safe.
void set_log_sink(std::function<void(const std::string& line)> sink);

}  // namespace sphdrop::jobs
