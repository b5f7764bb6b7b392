// The shared job store: one PostgreSQL database that API nodes and worker nodes on any number
// of machines use at once (libpq; see docs/architecture.md for why not libpqxx).
// - Claims: UPDATE ... WHERE id = (SELECT ... FOR UPDATE SKIP LOCKED) RETURNING, so concurrent
//   workers never wait on each other's rows; the lease (lease_until, by the database's clock)
//   and the attempt number fence a holder whose lease was reaped.
// - Wake-ups: NOTIFY inside the submit transaction (delivered on commit only); a listener
//   thread with its own connection calls the submit listener on every node.
// - Failures: a small pool of connections, each statement under a deadline; a lost connection
//   is replaced on next use with exponential back-off, and meanwhile calls fail at once with
//   StoreError (the HTTP layer answers 503 with Retry-After) instead of hanging.
// - Schema: numbered migrations applied by the binary at start under an advisory lock (several
//   nodes may start at once).
#pragma once

#include "jobs/job_store.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace sphdrop::jobs {

namespace pg {
class Connection;
}

struct PgStoreOptions {
  int pool_size = 4;                                  // connections for statements
  std::chrono::milliseconds statement_timeout{10'000};  // per statement, both sides
  std::chrono::milliseconds borrow_timeout{5'000};  // waiting for a free pooled connection
  std::chrono::milliseconds max_backoff{5'000};     // between reconnection attempts
  std::string application_name = "sphdrop";
  Millis key_retention_ms = 24LL * 3600 * 1000;     // idempotency keys
};

class PgJobStore final : public JobStore {
 public:
  /// Connects to `conninfo` (a libpq URI, postgresql://..., or key=value string) and brings the
  /// schema up to date. Throws StoreError when the database cannot be reached or migrated.
  explicit PgJobStore(std::string conninfo, PgStoreOptions options = {});
  ~PgJobStore() override;
  PgJobStore(const PgJobStore&) = delete;
  PgJobStore& operator=(const PgJobStore&) = delete;

  std::string describe() const override;
  SubmitResult submit(const NewJob& job, const SubmitLimits& limits) override;
  SubmitResult submit_sweep(const NewJob& sweep, const std::vector<NewJob>& children,
                            const SubmitLimits& limits) override;
  /// Starts the listener thread (its own connection, LISTEN) and waits until it listens.
  void set_submit_listener(std::function<void()> listener) override;
  std::optional<JobRecord> get(const std::string& id, const Viewer& viewer) override;
  ListPage list(const ListQuery& query) override;
  std::optional<Tombstone> tombstone(const std::string& id, const Viewer& viewer) override;
  std::optional<long> queue_position(const std::string& id, const Viewer& viewer) override;
  JobCounts count(const CountQuery& query) override;
  std::optional<JobRecord> request_cancel(const std::string& id, const Viewer& viewer) override;
  RemoveResult remove(const std::string& id, const Viewer& viewer) override;
  std::vector<std::string> purge_finished(Millis finished_before, int limit) override;
  int forget_tombstones(Millis removed_before) override;
  std::optional<JobRecord> claim(const ClaimRequest& request) override;
  LeaseState heartbeat(const Lease& lease, Millis lease_ms, const ProgressUpdate& update) override;
  bool finish(const Lease& lease, const Outcome& outcome) override;
  bool release(const Lease& lease, const std::string& message, double wall_seconds) override;
  int requeue_expired() override;
  int requeue_all_running(const std::string& message) override;
  std::vector<ClaimRecord> claim_history(const std::optional<std::string>& job_id) override;

  /// The schema version the database is at (the latest migration applied).
  int schema_version();

 private:
  class Lend;
  std::unique_ptr<pg::Connection> connect();
  std::unique_ptr<pg::Connection> borrow();
  void give_back(std::unique_ptr<pg::Connection> c);
  template <class F>
  auto in_transaction(F&& body);
  template <class F>
  auto read(F&& body);
  SubmitResult submit_sweep_or_job(const NewJob& job, const std::vector<NewJob>* children,
                                   const SubmitLimits& limits);
  void listen_loop();

  std::string conninfo_;
  PgStoreOptions options_;

  std::mutex pool_mutex_;
  std::condition_variable pool_cv_;
  std::vector<std::unique_ptr<pg::Connection>> idle_;
  int lent_ = 0;
  std::chrono::steady_clock::time_point next_connect_{};
  std::chrono::milliseconds backoff_{0};
  bool reported_down_ = false;
  bool opened_ = false;  // the schema is in place; from now on outages are logged here

  std::mutex listener_mutex_;
  std::function<void()> listener_;
  std::condition_variable listening_cv_;
  bool listening_ = false;  // the first LISTEN is in place
  std::thread listen_thread_;
  std::atomic<bool> stopping_{false};
  int wake_pipe_[2] = {-1, -1};
};

}  // namespace sphdrop::jobs
