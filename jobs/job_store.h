// JobStore: where jobs live between the HTTP layer and the workers. The server only ever talks
// to this interface (through JobService); SqliteJobStore is the embedded store of one machine,
// PgJobStore the shared store of several (workers on many machines claiming jobs by
// `FOR UPDATE SKIP LOCKED` under leases; see docs/architecture.md).
//
// Concurrency contract every implementation keeps (tests/jobs/job_store_contract.cpp checks it
// against each store):
// - submit() is atomic: the row (and its idempotency key) is durable when it returns, so the
//   201 that follows can always be polled; the queue-depth and owner quotas are checked in the
//   same transaction; a reused key never creates a second job (unique constraint, not
//   check-then-insert). submit_sweep() stores a sweep and all its children, or nothing.
// - claim() hands each accepted job to exactly one worker, with a lease and a fencing token
//   (the attempt number). heartbeat()/finish()/release() act only while the caller's Lease is
//   still the job's current claim (status running, same worker, same attempt), so a holder
//   whose lease was reaped and re-claimed can never write progress, heartbeat or finish it.
// - Every claim is recorded (claim_history) with how it ended; at no time do two claims of one
//   job stand open.
// - Client-facing reads and changes name a Viewer: a principal sees only the jobs it owns, and
//   another principal's job looks exactly like a job that does not exist; an admin sees all.
// - remove()/purge_finished() leave a tombstone per job so that the HTTP layer can tell "gone"
//   (410) from "never existed" (404).
#pragma once

#include "jobs/job.h"

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace sphdrop::jobs {

/// The store cannot be used (I/O error, database locked too long, full disk, connection to the
/// database lost); every implementation throws this, and the HTTP layer answers 503.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// On whose behalf a client-facing call runs. A principal sees the jobs it owns; an admin sees
/// every job. Workers, retention and the service itself use Viewer::all().
struct Viewer {
  std::string principal;
  bool admin = false;

  static Viewer all() { return {"", true}; }
  static Viewer of(std::string principal, bool admin = false) {
    return {std::move(principal), admin};
  }
  bool sees(const std::string& owner) const { return admin || owner == principal; }
};

/// Limits checked inside the submit transaction; 0 = no limit.
struct SubmitLimits {
  long max_queued = 0;          // accepted jobs of everyone
  long owner_max_queued = 0;    // accepted jobs of the submitting owner
  long owner_max_active = 0;    // accepted + running jobs of the submitting owner
};

struct SubmitResult {
  enum class Outcome {
    Created,           // new job stored
    Replayed,          // same idempotency key and body: the original job
    KeyConflict,       // same key, different body: nothing stored
    QueueFull,         // max_queued accepted jobs already waiting: nothing stored
    OwnerQueuedQuota,  // the owner has owner_max_queued accepted jobs: nothing stored
    OwnerActiveQuota,  // the owner has owner_max_active accepted + running jobs: nothing stored
  };
  Outcome outcome = Outcome::Created;
  std::optional<JobRecord> job;  // Created, Replayed (for a sweep: the sweep's own record)
};

struct ListQuery {
  ListQuery() = default;
  explicit ListQuery(Viewer v) : viewer(std::move(v)) {}

  Viewer viewer;                           // whose jobs (default: nobody's; set it)
  int limit = 20;
  std::optional<std::int64_t> before_seq;  // cursor: jobs older than this one
  std::vector<JobStatus> statuses;         // empty: any
  std::optional<std::string> process_id;
  std::optional<std::string> sweep_id;     // only the children of this sweep
  std::optional<Millis> created_after, created_before;  // inclusive bounds on `created`
  /// Bounds on the run time in seconds (started to finished, or to now while running); a
  /// bound leaves out jobs that never started.
  std::optional<double> min_duration_seconds, max_duration_seconds;
};

struct ListPage {
  std::vector<JobRecord> jobs;               // newest first
  std::optional<std::int64_t> next_before;   // set when more jobs follow
};

/// Which jobs count() counts; every field narrows.
struct CountQuery {
  std::optional<std::string> owner;
  std::optional<std::string> sweep_id;
  bool active_only = false;  // accepted and running only (cheap, for /health)
};

struct JobCounts {
  long accepted = 0, running = 0, successful = 0, failed = 0, dismissed = 0;
  long of(JobStatus s) const;
  long total() const { return accepted + running + successful + failed + dismissed; }
};
using QueueCounts = JobCounts;

/// What a worker asks for.
struct ClaimRequest {
  std::string worker;                  // unique per worker thread and process
  Millis lease_ms = 60'000;
  std::vector<std::string> processes;  // process ids this worker runs; empty: any
};

/// One claim of a job: the fencing token that every worker call carries.
struct Lease {
  std::string job_id;
  std::string worker;
  int attempt = 0;
};
/// The lease of a record that claim() returned.
Lease lease_of(const JobRecord& claimed);

/// What a worker reports while it runs.
struct ProgressUpdate {
  int progress = 0;
  std::string message;
  json sim;
  std::optional<double> eta_seconds;
  double wall_seconds = 0;  // total over attempts
};

struct LeaseState {
  bool held = false;              // false: the job was reaped, re-claimed or finished; stop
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

/// A job that is no longer stored: what remove() and purge_finished() leave behind.
struct Tombstone {
  std::string id;
  std::string owner;
  Millis removed = 0;
  std::string reason;  // "removed" (by its owner) or "retention"
};

struct RemoveResult {
  enum class Outcome {
    Removed,   // record gone, tombstone left; `removed` lists the ids (a sweep: with children)
    NotFinal,  // the job (or a child of the sweep) is accepted or running: nothing removed
    NotFound,  // no such job, or not the viewer's
  };
  Outcome outcome = Outcome::NotFound;
  std::vector<std::string> removed;  // whose directories the caller deletes
};

/// One claim of one job, as the store recorded it.
struct ClaimRecord {
  std::string job_id;
  int attempt = 0;
  std::string worker;
  Millis claimed = 0;
  std::optional<Millis> ended;  // empty while the claim stands
  /// How it ended: "successful", "failed", "dismissed" (finish), "released" (release),
  /// "expired" (requeue_expired), "requeued" (requeue_all_running); empty while it stands.
  std::string how;
};

class JobStore {
 public:
  virtual ~JobStore() = default;

  /// "sqlite:/data/jobs.db", "postgresql://host/db" (no password): for logs.
  virtual std::string describe() const = 0;

  // --- submission ----------------------------------------------------------------------------
  /// Inserts the job unless a limit or the idempotency key says otherwise; see SubmitResult.
  virtual SubmitResult submit(const NewJob& job, const SubmitLimits& limits) = 0;
  /// A sweep: the parent `sweep` and its `children` (their sweep_id set to the parent's id) in
  /// one transaction, or nothing. The children count against the limits as accepted jobs of the
  /// parent's owner; the idempotency key is the parent's. The parent is not claimed before all
  /// its children are final (a worker of its process then assembles the results).
  virtual SubmitResult submit_sweep(const NewJob& sweep, const std::vector<NewJob>& children,
                                    const SubmitLimits& limits) = 0;
  /// Called after each committed submission, from any node for a shared store (wakes idle
  /// workers). Set before workers start; the callback must be quick and must not throw.
  virtual void set_submit_listener(std::function<void()> listener) = 0;

  // --- reads (client-facing: filtered by the viewer) -----------------------------------------
  virtual std::optional<JobRecord> get(const std::string& id, const Viewer& viewer) = 0;
  virtual ListPage list(const ListQuery& query) = 0;
  /// The tombstone of a removed job the viewer owned; nothing otherwise.
  virtual std::optional<Tombstone> tombstone(const std::string& id, const Viewer& viewer) = 0;
  /// 1 for the job the next claim takes, 2 for the one after, ...: accepted jobs of the same
  /// process submitted before it, plus one. Nothing when the job is not accepted or not seen.
  virtual std::optional<long> queue_position(const std::string& id, const Viewer& viewer) = 0;
  virtual JobCounts count(const CountQuery& query) = 0;
  /// Accepted and running jobs of everyone.
  JobCounts counts() { return count(CountQuery{std::nullopt, std::nullopt, true}); }

  // --- changes on behalf of clients ----------------------------------------------------------
  /// Cancel: an accepted job becomes dismissed at once; a running one gets cancel_requested
  /// (its worker stops and finishes it as dismissed); a final job is left alone. A sweep's
  /// children are cancelled with it, in the same transaction. Idempotent. Returns the job after
  /// the change, or nothing when it does not exist for the viewer.
  virtual std::optional<JobRecord> request_cancel(const std::string& id, const Viewer& viewer) = 0;
  /// Deletes a final job's record (with its idempotency key and claim history), leaving a
  /// tombstone; a sweep goes with all its children. The caller deletes their directories.
  virtual RemoveResult remove(const std::string& id, const Viewer& viewer) = 0;
  /// Retention: removes up to `limit` final jobs that finished before `finished_before`, oldest
  /// first, leaving tombstones (reason "retention"). Returns their ids; call again while it
  /// returns `limit` ids.
  virtual std::vector<std::string> purge_finished(Millis finished_before, int limit) = 0;
  /// Drops tombstones older than `removed_before` (afterwards those ids answer 404, not 410).
  virtual int forget_tombstones(Millis removed_before) = 0;

  // --- workers -------------------------------------------------------------------------------
  /// Takes the oldest claimable accepted job: status running, attempts + 1, lease of
  /// request.lease_ms, a claim record opened. Claimable: of one of request.processes, and, for
  /// a sweep, all its children final.
  virtual std::optional<JobRecord> claim(const ClaimRequest& request) = 0;
  /// Extends the lease and stores progress while `lease` is the job's current claim.
  virtual LeaseState heartbeat(const Lease& lease, Millis lease_ms, const ProgressUpdate& update) = 0;
  /// Ends the job while `lease` is its current claim; false when the lease was lost.
  virtual bool finish(const Lease& lease, const Outcome& outcome) = 0;
  /// Gives the job back to the queue (shutdown): accepted again, resumable from its
  /// checkpoint; dismissed instead when a cancel was requested. False when the lease was lost.
  virtual bool release(const Lease& lease, const std::string& message, double wall_seconds) = 0;
  /// Re-queues running jobs whose lease has ended by the store's clock (their worker died or
  /// lost touch). Safe to run from every node at once. Returns how many.
  virtual int requeue_expired() = 0;
  /// Single-node recovery at start-up: every running job belongs to a dead process; re-queue
  /// them all. A shared store relies on requeue_expired instead; never call this there.
  virtual int requeue_all_running(const std::string& message) = 0;
  /// The claims of one job (oldest first), or of every job when `job_id` is empty.
  virtual std::vector<ClaimRecord> claim_history(const std::optional<std::string>& job_id) = 0;
};

}  // namespace sphdrop::jobs
