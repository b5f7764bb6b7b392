// JobService: the operations behind the HTTP API, independent of HTTP. It validates and
// resolves submissions (schema, limits, from_job, idempotency) and forwards everything else to
// the JobStore; the worker pool is reached only through two hooks (wake on submit, cancel).
#pragma once

#include "core/config/run_config.h"
#include "core/config/schema.h"
#include "jobs/artifacts.h"
#include "jobs/job_store.h"

#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace sphdrop::jobs {

/// The service's limits, all configurable (sphdrop serve --help) and listed in /service-info.
/// Submissions over a cost limit are refused with the estimate (core/run/work_estimate.h)
/// and the limit's name in the problem.
struct Limits {
  std::size_t max_body_bytes = 256 * 1024;
  long max_particles = 20'000;
  double max_particle_steps = 2e9;  // particles x time steps of every phase (deformation too)
  long max_queued = 100;            // accepted jobs waiting; more: 503 + Retry-After
  double max_wall_seconds = 6 * 3600.0;  // per job; exceeded: failed, kind timeout
  int retry_after_seconds = 30;
  /// Estimated output bytes of one job at submission, and its disk quota while it runs
  /// (exceeded: failed, kind resource).
  double max_job_bytes = 2.0 * (1ull << 30);
  double max_frame_pixels = 3840.0 * 2160;  // width x height of one frame (4K UHD)
  /// Pixels painted for one frame, the canvas plus every particle's disc (clipped to the
  /// canvas): bounds the time one frame takes, during which a cancel waits (about 2 s here).
  double max_frame_paint = 2.5e8;
  double max_render_pixels = 1e11;  // pixels painted over all frames of a job
  /// Free bytes of the data directory's file system under which submissions get 507.
  std::uintmax_t min_free_bytes = 64ull << 20;
  // Quotas per principal (0 = none); a submission over one gets 429 + Retry-After.
  long owner_max_queued = 0;   // accepted jobs
  long owner_max_active = 0;   // accepted and running jobs
  double owner_max_bytes = 0;  // the principal's job folders, plus the new job's estimate
  long max_sweep_points = 64;  // points (child jobs) of one sph-drop-sweep job
  std::uintmax_t max_archive_bytes = 4ULL << 30;  // files put into one outputs.zip
};

struct SubmitRequest {
  json inputs;                             // the run configuration (a sweep document for sweeps)
  json tags;                               // null or {"key": "string"}
  std::optional<std::string> idempotency_key;
  std::string principal = "anonymous";     // who submits (the token's name): owner, key scope
  bool admin = false;                      // the principal may chain from anyone's job
  /// Problems the caller found in the envelope around the inputs; reported with the rest.
  std::vector<config::Problem> envelope_problems;
  /// Extra members of the canonical request stored with the job ("subscriber", "outputs").
  json extra = json::object();
  /// Validate and build the job, but store nothing (submit_sweep's check of each point).
  bool prepare_only = false;
};

struct SubmitResponse {
  enum class Kind { Created, Replayed, Invalid, KeyConflict, QueueFull, QuotaExceeded,
                    InsufficientStorage, Prepared };
  Kind kind = Kind::Invalid;
  std::optional<JobRecord> job;
  std::optional<NewJob> prepared;  // Prepared (prepare_only): the job that would be stored
  std::vector<config::Problem> problems;  // Invalid: every problem, with JSON pointers;
                                          // QuotaExceeded, InsufficientStorage: why, at ""
};

/// What DELETE /jobs/{id} did.
struct DismissResult {
  enum class Outcome {
    Cancelled,  // accepted or running: dismissed, or its worker is stopping it (record kept)
    Removed,    // final: its record and files are gone, a tombstone answers for it
    Busy,       // a sweep whose children still run: nothing removed
    Gone,       // removed before
    NotFound,   // no such job for this viewer
  };
  Outcome outcome = Outcome::NotFound;
  std::optional<JobRecord> job;  // Cancelled: after the change; Removed: as it was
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
  // Client-facing reads see what the viewer may see: another principal's job is exactly like
  // one that does not exist.
  std::optional<JobRecord> get(const std::string& id, const Viewer& viewer);
  ListPage list(const ListQuery& query) { return store_.list(query); }
  /// The tombstone of a job the viewer removed (or retention did): "410 Gone" rather than 404.
  std::optional<Tombstone> tombstone(const std::string& id, const Viewer& viewer);
  /// Position in the queue of an accepted job (1: next), else nothing.
  std::optional<long> queue_position(const std::string& id, const Viewer& viewer);
  /// Cancel (idempotent) without waiting for the worker; nothing when the job does not exist.
  std::optional<JobRecord> cancel(const std::string& id, const Viewer& viewer);
  /// DELETE: cancels an accepted or running job, removes a final one with its files.
  DismissResult dismiss(const std::string& id, const Viewer& viewer);
  /// Retention: removes every final job finished before `finished_before`, records and files;
  /// returns how many.
  int purge_finished(Millis finished_before);
  /// Drops the tombstones of jobs removed before `removed_before` (then: 404, not 410).
  int forget_tombstones(Millis removed_before) { return store_.forget_tombstones(removed_before); }
  /// A sph-drop-sweep job (jobs/sweep_submission.cpp): `inputs` is a sweep document
  /// (sweep/sweep_spec.h); every point is checked as an ordinary submission and stored as a
  /// child job with the sweep, in one transaction. Problems name the sweep document's pointers.
  SubmitResponse submit_sweep(const SubmitRequest& request);
  /// A sweep's children in point order (from the sweep's own record), as stored now.
  std::vector<JobRecord> sweep_children(const JobRecord& sweep);
  QueueCounts counts() { return store_.counts(); }
  /// Jobs by status (every status; for /metrics).
  JobCounts count(const CountQuery& query) { return store_.count(query); }

  const Limits& limits() const { return limits_; }
  const ArtifactStore& artifacts() const { return artifacts_; }

  /// FNV-1a 64 of a canonical request, as 16 hex digits (idempotency body comparison).
  static std::string request_hash(const json& canonical_request);

 private:
  /// The answer to a submission from the store's outcome (quota refusals say which quota);
  /// a created job is logged with `accepted_line` and wakes the workers.
  void settle(const SubmitResult& r, const std::string& principal, const std::string& accepted_line,
              SubmitResponse& out);
  /// The cost limits on the whole run: steps of every phase, outputs, rendering.
  void check_work(const RunConfig& run, long particles, std::vector<config::Problem>& problems) const;
  /// Why a new job of `owner` would exceed its disk quota, or nothing.
  std::optional<std::string> check_owner_disk(const std::string& owner, const RunConfig& run,
                                              double particles);
  /// Bytes in the folders of every job `owner` has.
  double owner_disk_usage(const std::string& owner);
  /// Deletes the folders of removed jobs; logs what it could not delete.
  void remove_folders(const std::vector<std::string>& ids, const std::string& why);

  JobStore& store_;
  const ArtifactStore& artifacts_;
  Limits limits_;
  std::function<void()> on_submitted_;
  std::function<void(const std::string&)> on_cancel_;
};

}  // namespace sphdrop::jobs
