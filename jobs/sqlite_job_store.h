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
  /// Opens (creating) the database and its schema. Throws StoreError.
  explicit SqliteJobStore(const std::filesystem::path& file, int readers = 4);
  ~SqliteJobStore() override;
  SqliteJobStore(const SqliteJobStore&) = delete;
  SqliteJobStore& operator=(const SqliteJobStore&) = delete;

  SubmitResult submit(const NewJob& job, long max_queued) override;
  std::optional<JobRecord> get(const std::string& id) override;
  ListPage list(const ListQuery& query) override;
  std::optional<JobRecord> request_cancel(const std::string& id) override;
  std::optional<JobRecord> claim(const std::string& worker, Millis lease_ms) override;
  LeaseState heartbeat(const std::string& id, const std::string& worker, Millis lease_ms,
                       const ProgressUpdate& update) override;
  bool finish(const std::string& id, const std::string& worker, const Outcome& outcome) override;
  bool release(const std::string& id, const std::string& worker, const std::string& message,
               double wall_seconds) override;
  int requeue_expired(Millis now) override;
  int requeue_all_running(const std::string& message) override;
  QueueCounts counts() override;

  /// Idempotency keys older than this are forgotten (default 24 h).
  void set_key_retention(Millis ms) { key_retention_ms_ = ms; }

 private:
  class Reader;
  sqlite3* writer_ = nullptr;
  std::mutex write_mutex_;
  std::vector<sqlite3*> readers_;
  std::vector<sqlite3*> free_readers_;
  std::mutex reader_mutex_;
  std::condition_variable reader_cv_;
  Millis key_retention_ms_ = 24LL * 3600 * 1000;
};

}  // namespace sphdrop::jobs
