// JobStore: where jobs live between the HTTP layer and the workers. The server only ever talks
// to this interface (through JobService), so a PostgreSQL store, with workers on many machines
// claiming jobs by `FOR UPDATE SKIP LOCKED` under leases, can replace SqliteJobStore without
// touching server/ (see docs/architecture.md).
//
// Concurrency contract every implementation keeps:
// - submit() is atomic: the row (and its idempotency key) is durable when it returns, so the
//   201 that follows can always be polled; the queue-depth limit is checked in the same
//   transaction; a reused key never creates a second job (unique constraint, not
//   check-then-insert).
// - claim() hands each accepted job to exactly one worker and gives it a lease; heartbeat()
//   extends the lease and stores progress; finish()/release() only act while the caller still
//   holds the lease (status running, same worker), so a reaped job cannot be finished twice.
#pragma once

#include "jobs/job.h"

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphdrop::jobs {

/// The store cannot be used (I/O error, database locked too long, full disk); every
/// implementation throws this, and the HTTP layer answers 503.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SubmitResult {
  enum class Outcome {
    Created,      // new job stored
    Replayed,     // same idempotency key and body: the original job
    KeyConflict,  // same key, different body: nothing stored
    QueueFull,    // max_queued accepted jobs already waiting: nothing stored
  };
  Outcome outcome = Outcome::Created;
  std::optional<JobRecord> job;  // Created, Replayed
};

struct ListQuery {
  int limit = 20;
  std::optional<std::int64_t> before_seq;  // cursor: jobs older than this one
  std::vector<JobStatus> statuses;         // empty: any
  std::optional<std::string> process_id;
};

struct ListPage {
  std::vector<JobRecord> jobs;               // newest first
  std::optional<std::int64_t> next_before;   // set when more jobs follow
};

/// What a worker reports while it runs.
struct ProgressUpdate {
  int progress = 0;
  std::string message;
  json sim;
  std::optional<double> eta_seconds;
  double wall_seconds = 0;  // total over attempts
};

struct LeaseState {
  bool held = false;              // false: the job was reaped or finished elsewhere; stop
  bool cancel_requested = false;  // DELETE /jobs/{id} arrived
};

/// How a run ended.
struct Outcome {
  JobStatus status = JobStatus::Successful;  // Successful, Failed or Dismissed
  std::string message;
  std::optional<std::string> failure_kind, failure_reason;
  std::optional<int> progress;  // unchanged when empty
  json sim;                     // unchanged when null
  double wall_seconds = 0;
};

struct QueueCounts {
  long accepted = 0, running = 0;
};

class JobStore {
 public:
  virtual ~JobStore() = default;

  /// Inserts the job unless `max_queued` accepted jobs already wait (0 = no limit) or the
  /// idempotency key was used before; see SubmitResult.
  virtual SubmitResult submit(const NewJob& job, long max_queued) = 0;
  virtual std::optional<JobRecord> get(const std::string& id) = 0;
  virtual ListPage list(const ListQuery& query) = 0;
  /// Cancel: an accepted job becomes dismissed at once; a running one gets cancel_requested
  /// (its worker stops and finishes it as dismissed); a final job is left alone. Idempotent.
  /// Returns the job after the change, or nothing when it does not exist.
  virtual std::optional<JobRecord> request_cancel(const std::string& id) = 0;

  /// Takes the oldest accepted job for `worker` with a lease of `lease_ms`; running, attempts+1.
  virtual std::optional<JobRecord> claim(const std::string& worker, Millis lease_ms) = 0;
  virtual LeaseState heartbeat(const std::string& id, const std::string& worker, Millis lease_ms,
                               const ProgressUpdate& update) = 0;
  /// Ends a running job held by `worker`; false when the lease was lost.
  virtual bool finish(const std::string& id, const std::string& worker, const Outcome& outcome) = 0;
  /// Gives a running job back to the queue (server shutdown): accepted again, resumable from its
  /// checkpoint; dismissed instead when a cancel was requested. False when the lease was lost.
  virtual bool release(const std::string& id, const std::string& worker, const std::string& message,
                       double wall_seconds) = 0;
  /// Re-queues running jobs whose lease ended before `now` (their worker died). Returns how many.
  virtual int requeue_expired(Millis now) = 0;
  /// Single-node recovery at start-up: every running job belongs to a dead process; re-queue
  /// them all. A multi-node store relies on requeue_expired instead.
  virtual int requeue_all_running(const std::string& message) = 0;
  virtual QueueCounts counts() = 0;
};

}  // namespace sphdrop::jobs
