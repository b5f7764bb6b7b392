// JobService: the operations behind the HTTP API, independent of HTTP. It validates and
// resolves submissions (schema, limits, from_job, idempotency) and forwards everything else to
// the JobStore; the worker pool is reached only through two hooks (wake on submit, cancel).
#pragma once

#include "core/config/schema.h"
#include "jobs/artifacts.h"
#include "jobs/job_store.h"

#include <functional>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace sphdrop::jobs {

/// The service's limits, all configurable (sphdrop serve --help) and listed in /service-info.
struct Limits {
  std::size_t max_body_bytes = 256 * 1024;
  long max_particles = 20'000;
  double max_particle_steps = 2e9;  // particles x time steps, a cost estimate
  long max_queued = 100;            // accepted jobs waiting; more: 503 + Retry-After
  double max_wall_seconds = 6 * 3600.0;  // per job; exceeded: failed, kind timeout
  int retry_after_seconds = 30;
  long max_sweep_points = 64;  // points (child jobs) of one sph-drop-sweep job
  std::uintmax_t max_archive_bytes = 4ULL << 30;  // files put into one outputs.zip
};

struct SubmitRequest {
  json inputs;                             // the run configuration (a sweep document for sweeps)
  json tags;                               // null or {"key": "string"}
  std::optional<std::string> idempotency_key;
  std::string principal = "anonymous";     // who submits (the token's name), scopes the key
  /// Problems the caller found in the envelope around the inputs; reported with the rest.
  std::vector<config::Problem> envelope_problems;
  /// Extra members of the canonical request stored with the job ("subscriber", "outputs").
  json extra = json::object();
  /// Validate and build the job, but store nothing (submit_sweep's check of each point).
  bool prepare_only = false;
};

struct SubmitResponse {
  enum class Kind { Created, Replayed, Invalid, KeyConflict, QueueFull, Prepared };
  Kind kind = Kind::Invalid;
  std::optional<JobRecord> job;
  std::optional<NewJob> prepared;  // Prepared (prepare_only): the job that would be stored
  std::vector<config::Problem> problems;  // Invalid: every problem, with JSON pointers
};

class JobService {
 public:
  static constexpr const char* kProcessId = "sph-drop";
  static constexpr const char* kSweepProcessId = "sph-drop-sweep";

  JobService(JobStore& store, const ArtifactStore& artifacts, Limits limits);

  /// Hooks into the local worker pool (both optional).
  void set_on_submitted(std::function<void()> hook) { on_submitted_ = std::move(hook); }
  void set_on_cancel(std::function<void(const std::string&)> hook) { on_cancel_ = std::move(hook); }

  SubmitResponse submit(const SubmitRequest& request);
  /// A sph-drop-sweep job (jobs/sweep_submission.cpp): `inputs` is a sweep document
  /// (sweep/sweep_spec.h); every point is checked as an ordinary submission and stored as a
  /// child job with the sweep, in one transaction. Problems name the sweep document's pointers.
  SubmitResponse submit_sweep(const SubmitRequest& request);
  /// A sweep's children in point order (from the sweep's own record), as stored now.
  std::vector<JobRecord> sweep_children(const JobRecord& sweep);
  // Every client sees every job until per-principal isolation (issue 9) uses the viewers.
  std::optional<JobRecord> get(const std::string& id) { return store_.get(id, Viewer::all()); }
  ListPage list(ListQuery query) {
    query.viewer = Viewer::all();
    return store_.list(query);
  }
  /// Cancel (idempotent); nothing when the job does not exist.
  std::optional<JobRecord> cancel(const std::string& id);
  QueueCounts counts() { return store_.counts(); }

  const Limits& limits() const { return limits_; }
  const ArtifactStore& artifacts() const { return artifacts_; }

  /// FNV-1a 64 of a canonical request, as 16 hex digits (idempotency body comparison).
  static std::string request_hash(const json& canonical_request);

 private:
  std::string new_id();

  JobStore& store_;
  const ArtifactStore& artifacts_;
  Limits limits_;
  std::function<void()> on_submitted_;
  std::function<void(const std::string&)> on_cancel_;
  std::mutex rng_mutex_;
  std::mt19937_64 rng_;
};

}  // namespace sphdrop::jobs
