// The embedded job store: one SQLite database file in WAL mode. Writes go through one
// connection under a mutex (SQLite allows one writer anyway) in BEGIN IMMEDIATE transactions;
// reads use a small pool of reader connections so that polling never waits behind a commit.
// The SQL is kept to what PostgreSQL also runs (UPDATE ... WHERE id = (SELECT ...) RETURNING,
// unique constraints, CASE), with `?` where PostgreSQL writes `$n`.
#pragma once

#include "jobs/job_store.h"

#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <vector>

struct sqlite3;

namespace sphdrop::jobs {

class SqliteJobStore final : public JobStore {
 public:
  /// Opens (creating) the database and brings its schema up to date (numbered migrations in
  /// the table schema_migrations). Throws StoreError.
  explicit SqliteJobStore(const std::filesystem::path& file, int readers = 4);
  ~SqliteJobStore() override;
  SqliteJobStore(const SqliteJobStore&) = delete;
  SqliteJobStore& operator=(const SqliteJobStore&) = delete;

  std::string describe() const override;
  SubmitResult submit(const NewJob& job, const SubmitLimits& limits) override;
  SubmitResult submit_sweep(const NewJob& sweep, const std::vector<NewJob>& children,
                            const SubmitLimits& limits) override;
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

  /// Idempotency keys older than this are forgotten (default 24 h).
  void set_key_retention(Millis ms) { key_retention_ms_ = ms; }
  /// The schema version the database is at (the latest migration applied).
  int schema_version();

 private:
  class Reader;
  SubmitResult submit_sweep_or_job(const NewJob& job, const std::vector<NewJob>* children,
                                   const SubmitLimits& limits);
  void close_claim(const Lease& lease, const char* how, Millis now);  // under write_mutex_
  void notify_submitted();

  std::filesystem::path file_;
  sqlite3* writer_ = nullptr;
  std::mutex write_mutex_;
  std::vector<sqlite3*> readers_;
  std::vector<sqlite3*> free_readers_;
  std::mutex reader_mutex_;
  std::condition_variable reader_cv_;
  Millis key_retention_ms_ = 24LL * 3600 * 1000;
  std::function<void()> submit_listener_;  // under write_mutex_
};

}  // namespace sphdrop::jobs
