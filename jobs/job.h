// The job record shared by the job store, the worker pool and the HTTP layer. Status names are
// those of OGC API - Processes - Part 1: Core 1.0 (statusCode.yaml).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sphdrop::jobs {

using nlohmann::json;

/// Milliseconds since the Unix epoch (UTC); the store's only time representation.
using Millis = std::int64_t;
Millis now_ms();
/// RFC 3339 UTC with second precision: "2025-01-01T10:00:00Z".
std::string format_time(Millis t);

/// "512 bytes", "3.2 MiB", "1.5 GiB" (binary units, 3 significant digits).
std::string format_bytes(double bytes);

/// A new job ID: 128 bits from the kernel's CSPRNG (getrandom(2)) as 32 lowercase hex digits,
/// so that IDs can be neither guessed nor predicted from others. Throws std::system_error when
/// the kernel gives no randomness.
std::string new_job_id();

enum class JobStatus { Accepted, Running, Successful, Failed, Dismissed };
const char* to_string(JobStatus s);
std::optional<JobStatus> parse_status(std::string_view s);
inline bool is_final(JobStatus s) {
  return s == JobStatus::Successful || s == JobStatus::Failed || s == JobStatus::Dismissed;
}

/// One job as stored. `request` is the canonical submitted body ({"inputs", "tags"}, inputs
/// normalised); `config` is the run configuration the worker runs (from_job resolved).
struct JobRecord {
  std::int64_t seq = 0;  // insertion order: the stable, newest-first listing key
  std::string id;
  std::string process_id;
  JobStatus status = JobStatus::Accepted;
  std::string message;
  json request;
  json config;
  json tags = json::object();
  std::optional<std::string> parent_id;  // initial.from_job
  std::string owner = "anonymous";      // the principal that submitted it
  std::optional<std::string> sweep_id;  // the sweep (a parent job) this job is a point of
  long particles = 0;
  long steps = 0;
  Millis created = 0, updated = 0;
  std::optional<Millis> started, finished;
  int progress = 0;  // 0-100
  json sim;          // null until the first heartbeat
  std::optional<double> eta_seconds;
  double wall_seconds = 0;  // summed over attempts
  std::optional<std::string> failure_kind, failure_reason;
  bool cancel_requested = false;
  int attempts = 0;  // claims so far; > 1 means the run resumes from its checkpoint
  std::optional<std::string> worker;
  std::optional<Millis> lease_until;
};

/// A job to insert. The key, if given, is unique per principal; `request_hash` identifies the
/// body so that a replay with a different body is detected.
struct NewJob {
  std::string id;
  std::string process_id;
  json request;
  json config;
  json tags = json::object();
  std::optional<std::string> parent_id;
  std::string owner = "anonymous";  // never empty
  std::optional<std::string> sweep_id;  // set by JobStore::submit_sweep for its children
  long particles = 0;
  long steps = 0;
  struct Key {
    std::string principal, key, request_hash;
  };
  std::optional<Key> idempotency;
};

}  // namespace sphdrop::jobs
