#include "jobs/sqlite_job_store.h"

#include "jobs/job_row.h"

#include <sqlite3.h>

#include <algorithm>
#include <string>
#include <utility>

namespace sphdrop::jobs {

namespace {

// The schema, as numbered migrations applied in order by the binary at start (a fresh file
// goes through the same steps as an old one). Types map one to one onto PostgreSQL (see
// pg_job_store.cpp: INTEGER PRIMARY KEY AUTOINCREMENT -> identity, TEXT json -> jsonb,
// *_ms -> timestamptz).
struct Migration {
  int version;
  const char* description;
  const char* sql;
};

const Migration kMigrations[] = {
    {1, "jobs and idempotency keys", R"SQL(
CREATE TABLE IF NOT EXISTS jobs (
  seq              INTEGER PRIMARY KEY AUTOINCREMENT,
  id               TEXT    NOT NULL UNIQUE,
  process_id       TEXT    NOT NULL,
  status           TEXT    NOT NULL
                   CHECK (status IN ('accepted','running','successful','failed','dismissed')),
  message          TEXT    NOT NULL DEFAULT '',
  request          TEXT    NOT NULL,
  config           TEXT    NOT NULL,
  tags             TEXT    NOT NULL DEFAULT '{}',
  parent_id        TEXT,
  particles        INTEGER NOT NULL,
  steps            INTEGER NOT NULL,
  created_ms       INTEGER NOT NULL,
  updated_ms       INTEGER NOT NULL,
  started_ms       INTEGER,
  finished_ms      INTEGER,
  progress         INTEGER NOT NULL DEFAULT 0,
  sim              TEXT,
  eta_seconds      REAL,
  wall_seconds     REAL    NOT NULL DEFAULT 0,
  failure_kind     TEXT,
  failure_reason   TEXT,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  attempts         INTEGER NOT NULL DEFAULT 0,
  worker           TEXT,
  lease_until_ms   INTEGER
);
CREATE INDEX IF NOT EXISTS jobs_status_seq ON jobs (status, seq);
CREATE TABLE IF NOT EXISTS idempotency_keys (
  principal    TEXT    NOT NULL,
  idem_key     TEXT    NOT NULL,
  request_hash TEXT    NOT NULL,
  job_id       TEXT    NOT NULL REFERENCES jobs (id),
  created_ms   INTEGER NOT NULL,
  PRIMARY KEY (principal, idem_key)
);
)SQL"},
    {2, "owners, sweeps, tombstones, claim history", R"SQL(
ALTER TABLE jobs ADD COLUMN owner TEXT NOT NULL DEFAULT 'anonymous';
ALTER TABLE jobs ADD COLUMN sweep_id TEXT;
-- a v1 job submitted with an idempotency key names its principal there
UPDATE jobs SET owner = (SELECT k.principal FROM idempotency_keys k WHERE k.job_id = jobs.id)
  WHERE EXISTS (SELECT 1 FROM idempotency_keys k WHERE k.job_id = jobs.id);
CREATE INDEX jobs_owner_status ON jobs (owner, status);
CREATE INDEX jobs_sweep ON jobs (sweep_id) WHERE sweep_id IS NOT NULL;
CREATE INDEX jobs_finished ON jobs (finished_ms) WHERE finished_ms IS NOT NULL;
CREATE TABLE tombstones (
  id         TEXT    PRIMARY KEY,
  owner      TEXT    NOT NULL,
  removed_ms INTEGER NOT NULL,
  reason     TEXT    NOT NULL
);
CREATE TABLE claims (
  job_id     TEXT    NOT NULL,
  attempt    INTEGER NOT NULL,
  worker     TEXT    NOT NULL,
  claimed_ms INTEGER NOT NULL,
  ended_ms   INTEGER,
  ended_how  TEXT,
  PRIMARY KEY (job_id, attempt)
);
-- jobs running when a v1 database is migrated hold a claim that was never recorded
INSERT INTO claims (job_id, attempt, worker, claimed_ms)
  SELECT id, attempts, COALESCE(worker, 'unknown'), updated_ms FROM jobs WHERE status = 'running';
)SQL"},
};

constexpr int kSchemaVersion = 2;

const char* const kColumns =
    "seq, id, process_id, status, message, request, config, tags, parent_id, particles, steps, "
    "created_ms, updated_ms, started_ms, finished_ms, progress, sim, eta_seconds, wall_seconds, "
    "failure_kind, failure_reason, cancel_requested, attempts, worker, lease_until_ms, owner, "
    "sweep_id";

[[noreturn]] void fail(sqlite3* db, const std::string& what) {
  throw StoreError("job store: " + what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"));
}

void exec(sqlite3* db, const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw StoreError(std::string("job store: ") + msg);
  }
}

/// A prepared statement with positional binding (1-based, in order of appearance).
class Stmt {
 public:
  Stmt(sqlite3* db, const std::string& sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st_, nullptr) != SQLITE_OK)
      fail(db, "prepare");
  }
  ~Stmt() { sqlite3_finalize(st_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  Stmt& bind(std::int64_t v) { return check(sqlite3_bind_int64(st_, ++n_, v)); }
  Stmt& bind(int v) { return bind(static_cast<std::int64_t>(v)); }
  Stmt& bind(double v) { return check(sqlite3_bind_double(st_, ++n_, v)); }
  Stmt& bind(const std::string& v) {
    return check(sqlite3_bind_text(st_, ++n_, v.data(), static_cast<int>(v.size()),
                                   SQLITE_TRANSIENT));
  }
  Stmt& bind(const char* v) { return bind(std::string(v)); }
  Stmt& bind_null() { return check(sqlite3_bind_null(st_, ++n_)); }
  template <class T>
  Stmt& bind(const std::optional<T>& v) {
    return v ? bind(*v) : bind_null();
  }

  /// Advances; true when a row is available.
  bool step() {
    const int rc = sqlite3_step(st_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    fail(db_, "step");
  }
  void run() {
    while (step()) {
    }
  }

  bool is_null(int c) const { return sqlite3_column_type(st_, c) == SQLITE_NULL; }
  std::int64_t i64(int c) const { return sqlite3_column_int64(st_, c); }
  double real(int c) const { return sqlite3_column_double(st_, c); }
  std::string text(int c) const {
    const auto* p = sqlite3_column_text(st_, c);
    return p ? std::string(reinterpret_cast<const char*>(p),
                           static_cast<size_t>(sqlite3_column_bytes(st_, c)))
             : std::string();
  }
  std::optional<std::string> opt_text(int c) const {
    if (is_null(c)) return std::nullopt;
    return text(c);
  }
  bool flag(int c) const { return i64(c) != 0; }
  std::optional<std::int64_t> opt_i64(int c) const {
    if (is_null(c)) return std::nullopt;
    return i64(c);
  }

 private:
  Stmt& check(int rc) {
    if (rc != SQLITE_OK) fail(db_, "bind");
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* st_ = nullptr;
  int n_ = 0;
};

/// BEGIN IMMEDIATE ... COMMIT; rolls back when destroyed uncommitted (an exception).
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { exec(db_, "BEGIN IMMEDIATE"); }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void commit() {
    exec(db_, "COMMIT");
    done_ = true;
  }
  void rollback() {
    exec(db_, "ROLLBACK");
    done_ = true;
  }

 private:
  sqlite3* db_;
  bool done_ = false;
};

JobRecord read_row(const Stmt& s) { return read_job_row(s); }

sqlite3* open_connection(const std::filesystem::path& file, bool read_only) {
  sqlite3* db = nullptr;
  const int flags = (read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) |
                    SQLITE_OPEN_NOMUTEX;
  if (sqlite3_open_v2(file.c_str(), &db, flags, nullptr) != SQLITE_OK) {
    std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    throw StoreError("job store: cannot open " + file.string() + ": " + msg);
  }
  sqlite3_busy_timeout(db, 5000);
  sqlite3_extended_result_codes(db, 1);
  return db;
}

std::optional<JobRecord> select_job(sqlite3* db, const std::string& id) {
  Stmt s(db, std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?");
  s.bind(id);
  if (!s.step()) return std::nullopt;
  return read_row(s);
}

std::optional<JobRecord> select_seen(sqlite3* db, const std::string& id, const Viewer& viewer) {
  auto job = select_job(db, id);
  if (job && !viewer.sees(job->owner)) return std::nullopt;
  return job;
}

bool table_exists(sqlite3* db, const char* name) {
  Stmt s(db, "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = ?");
  s.bind(name);
  return s.step();
}

/// Brings the schema to kSchemaVersion in one transaction (all steps or none). A database that
/// predates the migrations table (version 1, PRAGMA user_version = 1) is recorded as version 1.
void migrate(sqlite3* db) {
  Transaction tx(db);
  const bool had_jobs = table_exists(db, "jobs");
  exec(db,
       "CREATE TABLE IF NOT EXISTS schema_migrations (version INTEGER PRIMARY KEY, "
       "description TEXT NOT NULL, applied_ms INTEGER NOT NULL)");
  int current = 0;
  {
    Stmt s(db, "SELECT COALESCE(max(version), 0) FROM schema_migrations");
    s.step();
    current = static_cast<int>(s.i64(0));
  }
  if (current == 0 && had_jobs) {
    Stmt s(db, "INSERT INTO schema_migrations VALUES (1, 'found: a v1 database', ?)");
    s.bind(now_ms()).run();
    current = 1;
  }
  if (current > kSchemaVersion)
    throw StoreError("job store: the database has schema version " + std::to_string(current) +
                     ", newer than this sphdrop understands (" + std::to_string(kSchemaVersion) +
                     "); run a newer sphdrop");
  for (const auto& m : kMigrations) {
    if (m.version <= current) continue;
    exec(db, m.sql);
    Stmt s(db, "INSERT INTO schema_migrations VALUES (?, ?, ?)");
    s.bind(m.version).bind(m.description).bind(now_ms()).run();
  }
  exec(db, ("PRAGMA user_version = " + std::to_string(kSchemaVersion)).c_str());
  tx.commit();
}

/// The limits of SubmitLimits against the stored jobs, for `adding` new accepted jobs of
/// `owner`; the refusing outcome, or nothing.
std::optional<SubmitResult::Outcome> over_limit(sqlite3* db, const SubmitLimits& limits,
                                                const std::string& owner, long adding) {
  auto count = [&](const std::string& sql, bool by_owner) {
    Stmt q(db, sql);
    if (by_owner) q.bind(owner);
    q.step();
    return q.i64(0);
  };
  if (limits.max_queued > 0 &&
      count("SELECT count(*) FROM jobs WHERE status = 'accepted'", false) + adding > limits.max_queued)
    return SubmitResult::Outcome::QueueFull;
  if (limits.owner_max_queued > 0 &&
      count("SELECT count(*) FROM jobs WHERE owner = ? AND status = 'accepted'", true) + adding >
          limits.owner_max_queued)
    return SubmitResult::Outcome::OwnerQueuedQuota;
  if (limits.owner_max_active > 0 &&
      count("SELECT count(*) FROM jobs WHERE owner = ? AND status IN ('accepted', 'running')",
            true) + adding > limits.owner_max_active)
    return SubmitResult::Outcome::OwnerActiveQuota;
  return std::nullopt;
}

void insert_job(sqlite3* db, const NewJob& job, const std::string& owner,
                const std::optional<std::string>& sweep_id, Millis now) {
  if (owner.empty()) throw std::invalid_argument("job store: a job needs an owner");
  Stmt ins(db,
           "INSERT INTO jobs (id, process_id, status, message, request, config, tags, parent_id, "
           "particles, steps, created_ms, updated_ms, owner, sweep_id) "
           "VALUES (?, ?, 'accepted', 'queued', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  ins.bind(job.id).bind(job.process_id).bind(job.request.dump()).bind(job.config.dump())
      .bind(job.tags.dump()).bind(job.parent_id).bind(job.particles).bind(job.steps)
      .bind(now).bind(now).bind(owner).bind(sweep_id).run();
}

/// The earlier submission under the job's idempotency key: a replay or a conflict.
std::optional<SubmitResult> existing_key(sqlite3* db, const NewJob& job) {
  if (!job.idempotency) return std::nullopt;
  Stmt s(db, "SELECT request_hash, job_id FROM idempotency_keys WHERE principal = ? AND idem_key = ?");
  s.bind(job.idempotency->principal).bind(job.idempotency->key);
  if (!s.step()) return std::nullopt;
  SubmitResult r;
  if (s.text(0) != job.idempotency->request_hash) {
    r.outcome = SubmitResult::Outcome::KeyConflict;
  } else {
    r.outcome = SubmitResult::Outcome::Replayed;
    r.job = select_job(db, s.text(1));
  }
  return r;
}

/// Deletes one job's rows and leaves its tombstone.
void bury(sqlite3* db, const std::string& id, const std::string& owner, const char* reason,
          Millis now) {
  Stmt(db, "DELETE FROM idempotency_keys WHERE job_id = ?").bind(id).run();
  Stmt(db, "DELETE FROM claims WHERE job_id = ?").bind(id).run();
  Stmt(db, "DELETE FROM jobs WHERE id = ?").bind(id).run();
  Stmt(db, "INSERT INTO tombstones (id, owner, removed_ms, reason) VALUES (?, ?, ?, ?) "
           "ON CONFLICT (id) DO NOTHING")
      .bind(id).bind(owner).bind(now).bind(reason).run();
}

/// Closes the open claim of each running job that `where` selects (same parameters).
const char* const kCloseClaims =
    "UPDATE claims SET ended_ms = ?, ended_how = ? WHERE ended_ms IS NULL AND "
    "(job_id, attempt) IN (SELECT id, attempts FROM jobs ";

// Back to the queue, or dismissed when a cancel is pending. A WHERE clause follows.
const char* const kRequeue =
    "UPDATE jobs SET "
    "status = CASE WHEN cancel_requested = 1 THEN 'dismissed' ELSE 'accepted' END, "
    "message = CASE WHEN cancel_requested = 1 THEN 'dismissed' ELSE ? END, "
    "finished_ms = CASE WHEN cancel_requested = 1 THEN ? ELSE NULL END, "
    "updated_ms = ?, worker = NULL, lease_until_ms = NULL, eta_seconds = NULL ";

}  // namespace

/// A reader connection borrowed from the pool for one query.
class SqliteJobStore::Reader {
 public:
  explicit Reader(SqliteJobStore& store) : store_(store) {
    std::unique_lock<std::mutex> lock(store_.reader_mutex_);
    store_.reader_cv_.wait(lock, [&] { return !store_.free_readers_.empty(); });
    db_ = store_.free_readers_.back();
    store_.free_readers_.pop_back();
  }
  ~Reader() {
    {
      std::lock_guard<std::mutex> lock(store_.reader_mutex_);
      store_.free_readers_.push_back(db_);
    }
    store_.reader_cv_.notify_one();
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;
  sqlite3* db() const { return db_; }

 private:
  SqliteJobStore& store_;
  sqlite3* db_ = nullptr;
};

SqliteJobStore::SqliteJobStore(const std::filesystem::path& file, int readers) : file_(file) {
  writer_ = open_connection(file, false);
  try {
    // WAL: readers never block the writer; FULL: a commit is on disk before submit() returns,
    // so an accepted job survives a power cut as well as kill -9.
    exec(writer_, "PRAGMA journal_mode = WAL");
    exec(writer_, "PRAGMA synchronous = FULL");
    exec(writer_, "PRAGMA foreign_keys = ON");
    migrate(writer_);
    for (int i = 0; i < std::max(1, readers); ++i) {
      readers_.push_back(open_connection(file, true));
      free_readers_.push_back(readers_.back());
    }
  } catch (...) {
    for (auto* r : readers_) sqlite3_close(r);
    sqlite3_close(writer_);
    throw;
  }
}

SqliteJobStore::~SqliteJobStore() {
  for (auto* r : readers_) sqlite3_close(r);
  sqlite3_close(writer_);
}

std::string SqliteJobStore::describe() const { return "sqlite:" + file_.string(); }

int SqliteJobStore::schema_version() {
  Reader r(*this);
  Stmt s(r.db(), "SELECT max(version) FROM schema_migrations");
  s.step();
  return static_cast<int>(s.i64(0));
}

void SqliteJobStore::set_submit_listener(std::function<void()> listener) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  submit_listener_ = std::move(listener);
}

void SqliteJobStore::notify_submitted() {
  std::function<void()> listener;
  {
    std::lock_guard<std::mutex> lock(write_mutex_);
    listener = submit_listener_;
  }
  if (listener) listener();
}

SubmitResult SqliteJobStore::submit(const NewJob& job, const SubmitLimits& limits) {
  return submit_sweep_or_job(job, nullptr, limits);
}

SubmitResult SqliteJobStore::submit_sweep(const NewJob& sweep, const std::vector<NewJob>& children,
                                          const SubmitLimits& limits) {
  return submit_sweep_or_job(sweep, &children, limits);
}

SubmitResult SqliteJobStore::submit_sweep_or_job(const NewJob& job,
                                                 const std::vector<NewJob>* children,
                                                 const SubmitLimits& limits) {
  SubmitResult result;
  {
    std::lock_guard<std::mutex> lock(write_mutex_);
    const Millis now = now_ms();
    Transaction tx(writer_);
    if (job.idempotency) {
      Stmt purge(writer_, "DELETE FROM idempotency_keys WHERE created_ms < ?");
      purge.bind(now - key_retention_ms_).run();
      if (auto r = existing_key(writer_, job)) {
        tx.commit();
        return *r;
      }
    }
    const long adding = 1 + (children ? static_cast<long>(children->size()) : 0);
    if (auto refused = over_limit(writer_, limits, job.owner, adding)) {
      tx.rollback();
      return {*refused, std::nullopt};
    }
    insert_job(writer_, job, job.owner, std::nullopt, now);
    if (children)
      for (const auto& child : *children) insert_job(writer_, child, job.owner, job.id, now);
    if (job.idempotency) {
      // The unique constraint decides, not the SELECT above: another process may have inserted
      // the same key since (PostgreSQL: the same INSERT ... ON CONFLICT DO NOTHING).
      Stmt key(writer_,
               "INSERT INTO idempotency_keys (principal, idem_key, request_hash, job_id, created_ms) "
               "VALUES (?, ?, ?, ?, ?) ON CONFLICT (principal, idem_key) DO NOTHING");
      key.bind(job.idempotency->principal).bind(job.idempotency->key)
          .bind(job.idempotency->request_hash).bind(job.id).bind(now).run();
      if (sqlite3_changes(writer_) == 0) {
        tx.rollback();
        Transaction again(writer_);
        auto r = existing_key(writer_, job);
        again.commit();
        if (r) return *r;
        throw StoreError("job store: idempotency key vanished during submit");
      }
    }
    result = {SubmitResult::Outcome::Created, select_job(writer_, job.id)};
    tx.commit();
  }
  notify_submitted();
  return result;
}

std::optional<JobRecord> SqliteJobStore::get(const std::string& id, const Viewer& viewer) {
  Reader r(*this);
  return select_seen(r.db(), id, viewer);
}

ListPage SqliteJobStore::list(const ListQuery& query) {
  std::string sql = std::string("SELECT ") + kColumns + " FROM jobs WHERE 1 = 1";
  if (!query.viewer.admin) sql += " AND owner = ?";
  if (query.before_seq) sql += " AND seq < ?";
  if (!query.statuses.empty()) {
    sql += " AND status IN (";
    for (size_t i = 0; i < query.statuses.size(); ++i) sql += i ? ", ?" : "?";
    sql += ")";
  }
  if (query.process_id) sql += " AND process_id = ?";
  if (query.sweep_id) sql += " AND sweep_id = ?";
  if (query.created_after) sql += " AND created_ms >= ?";
  if (query.created_before) sql += " AND created_ms <= ?";
  const char* const run_ms = "(COALESCE(finished_ms, ?) - started_ms)";
  if (query.min_duration_seconds)
    sql += std::string(" AND started_ms IS NOT NULL AND ") + run_ms + " >= ?";
  if (query.max_duration_seconds)
    sql += std::string(" AND started_ms IS NOT NULL AND ") + run_ms + " <= ?";
  sql += " ORDER BY seq DESC LIMIT ?";
  const int limit = std::max(1, query.limit);
  const Millis now = now_ms();

  Reader r(*this);
  Stmt s(r.db(), sql);
  if (!query.viewer.admin) s.bind(query.viewer.principal);
  if (query.before_seq) s.bind(*query.before_seq);
  for (auto st : query.statuses) s.bind(to_string(st));
  if (query.process_id) s.bind(*query.process_id);
  if (query.sweep_id) s.bind(*query.sweep_id);
  if (query.created_after) s.bind(*query.created_after);
  if (query.created_before) s.bind(*query.created_before);
  if (query.min_duration_seconds) s.bind(now).bind(*query.min_duration_seconds * 1000.0);
  if (query.max_duration_seconds) s.bind(now).bind(*query.max_duration_seconds * 1000.0);
  s.bind(limit + 1);  // one more than asked tells whether a next page exists
  ListPage page;
  while (s.step()) page.jobs.push_back(read_row(s));
  if (static_cast<int>(page.jobs.size()) > limit) {
    page.jobs.resize(static_cast<size_t>(limit));
    page.next_before = page.jobs.back().seq;
  }
  return page;
}

std::optional<Tombstone> SqliteJobStore::tombstone(const std::string& id, const Viewer& viewer) {
  Reader r(*this);
  Stmt s(r.db(), "SELECT id, owner, removed_ms, reason FROM tombstones WHERE id = ?");
  s.bind(id);
  if (!s.step()) return std::nullopt;
  Tombstone t{s.text(0), s.text(1), s.i64(2), s.text(3)};
  if (!viewer.sees(t.owner)) return std::nullopt;
  return t;
}

namespace {
// An accepted job that claim() may take: no unfinished children (a sweep waits for them).
const char* const kClaimable =
    "status = 'accepted' AND NOT EXISTS (SELECT 1 FROM jobs c WHERE c.sweep_id = jobs.id "
    "AND c.status IN ('accepted', 'running'))";
}  // namespace

std::optional<long> SqliteJobStore::queue_position(const std::string& id, const Viewer& viewer) {
  Reader r(*this);
  Stmt s(r.db(), std::string("SELECT seq, process_id, owner FROM jobs WHERE id = ? AND ") + kClaimable);
  s.bind(id);
  if (!s.step() || !viewer.sees(s.text(2))) return std::nullopt;
  Stmt ahead(r.db(), std::string("SELECT count(*) FROM jobs WHERE process_id = ? AND seq < ? AND ") +
                         kClaimable);
  ahead.bind(s.text(1)).bind(s.i64(0));
  ahead.step();
  return static_cast<long>(ahead.i64(0)) + 1;
}

JobCounts SqliteJobStore::count(const CountQuery& q) {
  std::string sql = "SELECT status, count(*) FROM jobs WHERE 1 = 1";
  if (q.active_only) sql += " AND status IN ('accepted', 'running')";
  if (q.owner) sql += " AND owner = ?";
  if (q.sweep_id) sql += " AND sweep_id = ?";
  sql += " GROUP BY status";
  Reader r(*this);
  Stmt s(r.db(), sql);
  if (q.owner) s.bind(*q.owner);
  if (q.sweep_id) s.bind(*q.sweep_id);
  JobCounts c;
  while (s.step()) {
    const long n = static_cast<long>(s.i64(1));
    switch (parse_status(s.text(0)).value_or(JobStatus::Failed)) {
      case JobStatus::Accepted: c.accepted = n; break;
      case JobStatus::Running: c.running = n; break;
      case JobStatus::Successful: c.successful = n; break;
      case JobStatus::Failed: c.failed = n; break;
      case JobStatus::Dismissed: c.dismissed = n; break;
    }
  }
  return c;
}

std::optional<JobRecord> SqliteJobStore::request_cancel(const std::string& id, const Viewer& viewer) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Transaction tx(writer_);
  if (!select_seen(writer_, id, viewer)) return std::nullopt;  // rolled back
  // the job itself and, for a sweep, its children
  for (const char* which : {"id = ?", "sweep_id = ?"}) {
    Stmt a(writer_,
           std::string("UPDATE jobs SET status = 'dismissed', message = 'dismissed before it started', "
                       "cancel_requested = 1, finished_ms = ?, updated_ms = ? "
                       "WHERE status = 'accepted' AND ") + which);
    a.bind(now).bind(now).bind(id).run();
    Stmt b(writer_,
           std::string("UPDATE jobs SET cancel_requested = 1, message = 'cancelling', updated_ms = ? "
                       "WHERE status = 'running' AND cancel_requested = 0 AND ") + which);
    b.bind(now).bind(id).run();
  }
  auto job = select_job(writer_, id);
  tx.commit();
  return job;
}

RemoveResult SqliteJobStore::remove(const std::string& id, const Viewer& viewer) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Transaction tx(writer_);
  RemoveResult out;
  const auto job = select_seen(writer_, id, viewer);
  if (!job) return out;  // NotFound
  std::vector<std::string> ids{id};
  bool all_final = is_final(job->status);
  {
    Stmt c(writer_, "SELECT id, status FROM jobs WHERE sweep_id = ?");
    c.bind(id);
    while (c.step()) {
      ids.push_back(c.text(0));
      if (!is_final(parse_status(c.text(1)).value_or(JobStatus::Failed))) all_final = false;
    }
  }
  if (!all_final) {
    out.outcome = RemoveResult::Outcome::NotFinal;
    return out;
  }
  for (const auto& victim : ids) bury(writer_, victim, job->owner, "removed", now);
  tx.commit();
  out.outcome = RemoveResult::Outcome::Removed;
  out.removed = std::move(ids);
  return out;
}

std::vector<std::string> SqliteJobStore::purge_finished(Millis finished_before, int limit) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Transaction tx(writer_);
  std::vector<std::pair<std::string, std::string>> victims;  // id, owner
  {
    // final jobs, but no point of a sweep that is still collecting its children
    Stmt s(writer_,
           "SELECT id, owner FROM jobs WHERE status IN ('successful', 'failed', 'dismissed') "
           "AND finished_ms < ? AND (sweep_id IS NULL OR NOT EXISTS (SELECT 1 FROM jobs p "
           "WHERE p.id = jobs.sweep_id AND p.status IN ('accepted', 'running'))) "
           "ORDER BY finished_ms, seq LIMIT ?");
    s.bind(finished_before).bind(std::max(1, limit));
    while (s.step()) victims.emplace_back(s.text(0), s.text(1));
  }
  std::vector<std::string> ids;
  for (const auto& [id, owner] : victims) {
    bury(writer_, id, owner, "retention", now);
    ids.push_back(id);
  }
  tx.commit();
  return ids;
}

int SqliteJobStore::forget_tombstones(Millis removed_before) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  Stmt s(writer_, "DELETE FROM tombstones WHERE removed_ms < ?");
  s.bind(removed_before).run();
  return sqlite3_changes(writer_);
}

std::optional<JobRecord> SqliteJobStore::claim(const ClaimRequest& request) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Transaction tx(writer_);
  // PostgreSQL: the same statement with "FOR UPDATE SKIP LOCKED" in the subquery.
  std::string sql =
      std::string("UPDATE jobs SET status = 'running', worker = ?, lease_until_ms = ?, "
                  "started_ms = COALESCE(started_ms, ?), updated_ms = ?, "
                  "attempts = attempts + 1, "
                  "message = CASE WHEN attempts > 0 THEN 'resuming from checkpoint' "
                  "ELSE 'starting' END "
                  "WHERE id = (SELECT id FROM jobs WHERE ") + kClaimable;
  if (!request.processes.empty()) {
    sql += " AND process_id IN (";
    for (size_t i = 0; i < request.processes.size(); ++i) sql += i ? ", ?" : "?";
    sql += ")";
  }
  sql += std::string(" ORDER BY seq LIMIT 1) RETURNING ") + kColumns;
  Stmt s(writer_, sql);
  s.bind(request.worker).bind(now + request.lease_ms).bind(now).bind(now);
  for (const auto& p : request.processes) s.bind(p);
  std::optional<JobRecord> job;
  if (s.step()) job = read_row(s);
  s.run();
  if (job) {
    Stmt c(writer_, "INSERT INTO claims (job_id, attempt, worker, claimed_ms) VALUES (?, ?, ?, ?)");
    c.bind(job->id).bind(job->attempts).bind(request.worker).bind(now).run();
  }
  tx.commit();
  return job;
}

LeaseState SqliteJobStore::heartbeat(const Lease& lease, Millis lease_ms, const ProgressUpdate& u) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Stmt s(writer_,
         "UPDATE jobs SET lease_until_ms = ?, updated_ms = ?, progress = ?, "
         "message = CASE WHEN cancel_requested = 1 THEN 'cancelling' ELSE ? END, "
         "sim = COALESCE(?, sim), eta_seconds = ?, wall_seconds = ? "
         "WHERE id = ? AND worker = ? AND attempts = ? AND status = 'running' "
         "RETURNING cancel_requested");
  s.bind(now + lease_ms).bind(now).bind(u.progress).bind(u.message)
      .bind(u.sim.is_null() ? std::optional<std::string>() : u.sim.dump())
      .bind(u.eta_seconds).bind(u.wall_seconds).bind(lease.job_id).bind(lease.worker)
      .bind(lease.attempt);
  LeaseState state;
  if (s.step()) {
    state.held = true;
    state.cancel_requested = s.i64(0) != 0;
  }
  s.run();
  return state;
}

void SqliteJobStore::close_claim(const Lease& lease, const char* how, Millis now) {
  Stmt c(writer_,
         "UPDATE claims SET ended_ms = ?, ended_how = ? "
         "WHERE job_id = ? AND attempt = ? AND ended_ms IS NULL");
  c.bind(now).bind(how).bind(lease.job_id).bind(lease.attempt).run();
}

bool SqliteJobStore::finish(const Lease& lease, const Outcome& o) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Transaction tx(writer_);
  Stmt s(writer_,
         "UPDATE jobs SET status = ?, message = ?, failure_kind = ?, failure_reason = ?, "
         "progress = COALESCE(?, progress), sim = COALESCE(?, sim), "
         "eta_seconds = CASE WHEN ? = 'successful' THEN 0 ELSE NULL END, "
         "wall_seconds = ?, finished_ms = ?, updated_ms = ?, lease_until_ms = NULL "
         "WHERE id = ? AND worker = ? AND attempts = ? AND status = 'running'");
  s.bind(to_string(o.status)).bind(o.message).bind(o.failure_kind).bind(o.failure_reason)
      .bind(o.progress).bind(o.sim.is_null() ? std::optional<std::string>() : o.sim.dump())
      .bind(to_string(o.status)).bind(o.wall_seconds).bind(now).bind(now).bind(lease.job_id)
      .bind(lease.worker).bind(lease.attempt).run();
  const bool held = sqlite3_changes(writer_) > 0;
  if (held) close_claim(lease, to_string(o.status), now);
  tx.commit();
  return held;
}

bool SqliteJobStore::release(const Lease& lease, const std::string& message, double wall_seconds) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Transaction tx(writer_);
  Stmt s(writer_, std::string(kRequeue) +
                      ", wall_seconds = ? WHERE id = ? AND worker = ? AND attempts = ? "
                      "AND status = 'running'");
  s.bind(message).bind(now).bind(now).bind(wall_seconds).bind(lease.job_id).bind(lease.worker)
      .bind(lease.attempt).run();
  const bool held = sqlite3_changes(writer_) > 0;
  if (held) close_claim(lease, "released", now);
  tx.commit();
  return held;
}

int SqliteJobStore::requeue_expired() {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Transaction tx(writer_);
  Stmt(writer_, std::string(kCloseClaims) + "WHERE status = 'running' AND lease_until_ms < ?)")
      .bind(now).bind("expired").bind(now).run();
  Stmt s(writer_, std::string(kRequeue) + "WHERE status = 'running' AND lease_until_ms < ?");
  s.bind("worker lost; re-queued to resume from its last checkpoint").bind(now).bind(now).bind(now)
      .run();
  const int n = sqlite3_changes(writer_);
  tx.commit();
  return n;
}

int SqliteJobStore::requeue_all_running(const std::string& message) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Transaction tx(writer_);
  Stmt(writer_, std::string(kCloseClaims) + "WHERE status = 'running')")
      .bind(now).bind("requeued").run();
  Stmt s(writer_, std::string(kRequeue) + "WHERE status = 'running'");
  s.bind(message).bind(now).bind(now).run();
  const int n = sqlite3_changes(writer_);
  tx.commit();
  return n;
}

std::vector<ClaimRecord> SqliteJobStore::claim_history(const std::optional<std::string>& job_id) {
  Reader r(*this);
  Stmt s(r.db(), std::string("SELECT job_id, attempt, worker, claimed_ms, ended_ms, ended_how "
                             "FROM claims") +
                     (job_id ? " WHERE job_id = ?" : "") + " ORDER BY rowid");
  if (job_id) s.bind(*job_id);
  std::vector<ClaimRecord> out;
  while (s.step())
    out.push_back({s.text(0), static_cast<int>(s.i64(1)), s.text(2), s.i64(3), s.opt_i64(4),
                   s.opt_text(5).value_or(std::string())});
  return out;
}

}  // namespace sphdrop::jobs
