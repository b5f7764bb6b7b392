#include "jobs/sqlite_job_store.h"

#include <sqlite3.h>

#include <algorithm>
#include <string>
#include <utility>

namespace sphdrop::jobs {

namespace {

// The schema. Types map one to one onto PostgreSQL (INTEGER PRIMARY KEY AUTOINCREMENT ->
// BIGINT GENERATED ALWAYS AS IDENTITY, TEXT json -> jsonb, *_ms -> timestamptz).
const char* const kSchema = R"SQL(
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
PRAGMA user_version = 1;
)SQL";

const char* const kColumns =
    "seq, id, process_id, status, message, request, config, tags, parent_id, particles, steps, "
    "created_ms, updated_ms, started_ms, finished_ms, progress, sim, eta_seconds, wall_seconds, "
    "failure_kind, failure_reason, cancel_requested, attempts, worker, lease_until_ms";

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

json parse_json_column(const std::string& text) {
  if (text.empty()) return nullptr;
  return json::parse(text, nullptr, /*allow_exceptions=*/false);
}

JobRecord read_row(const Stmt& s) {
  JobRecord r;
  r.seq = s.i64(0);
  r.id = s.text(1);
  r.process_id = s.text(2);
  r.status = parse_status(s.text(3)).value_or(JobStatus::Failed);
  r.message = s.text(4);
  r.request = parse_json_column(s.text(5));
  r.config = parse_json_column(s.text(6));
  r.tags = parse_json_column(s.text(7));
  if (!r.tags.is_object()) r.tags = json::object();
  r.parent_id = s.opt_text(8);
  r.particles = static_cast<long>(s.i64(9));
  r.steps = static_cast<long>(s.i64(10));
  r.created = s.i64(11);
  r.updated = s.i64(12);
  r.started = s.opt_i64(13);
  r.finished = s.opt_i64(14);
  r.progress = static_cast<int>(s.i64(15));
  if (!s.is_null(16)) r.sim = parse_json_column(s.text(16));
  if (!s.is_null(17)) r.eta_seconds = s.real(17);
  r.wall_seconds = s.real(18);
  r.failure_kind = s.opt_text(19);
  r.failure_reason = s.opt_text(20);
  r.cancel_requested = s.i64(21) != 0;
  r.attempts = static_cast<int>(s.i64(22));
  r.worker = s.opt_text(23);
  r.lease_until = s.opt_i64(24);
  return r;
}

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

SqliteJobStore::SqliteJobStore(const std::filesystem::path& file, int readers) {
  writer_ = open_connection(file, false);
  try {
    // WAL: readers never block the writer; FULL: a commit is on disk before submit() returns,
    // so an accepted job survives a power cut as well as kill -9.
    exec(writer_, "PRAGMA journal_mode = WAL");
    exec(writer_, "PRAGMA synchronous = FULL");
    exec(writer_, "PRAGMA foreign_keys = ON");
    exec(writer_, kSchema);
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

SubmitResult SqliteJobStore::submit(const NewJob& job, long max_queued) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Transaction tx(writer_);

  auto existing_key = [&]() -> std::optional<SubmitResult> {
    if (!job.idempotency) return std::nullopt;
    Stmt s(writer_,
           "SELECT request_hash, job_id FROM idempotency_keys WHERE principal = ? AND idem_key = ?");
    s.bind(job.idempotency->principal).bind(job.idempotency->key);
    if (!s.step()) return std::nullopt;
    SubmitResult r;
    if (s.text(0) != job.idempotency->request_hash) {
      r.outcome = SubmitResult::Outcome::KeyConflict;
    } else {
      r.outcome = SubmitResult::Outcome::Replayed;
      r.job = select_job(writer_, s.text(1));
    }
    return r;
  };

  if (job.idempotency) {
    Stmt purge(writer_, "DELETE FROM idempotency_keys WHERE created_ms < ?");
    purge.bind(now - key_retention_ms_).run();
    if (auto r = existing_key()) {
      tx.commit();
      return *r;
    }
  }
  if (max_queued > 0) {
    Stmt q(writer_, "SELECT count(*) FROM jobs WHERE status = 'accepted'");
    q.step();
    if (q.i64(0) >= max_queued) {
      tx.rollback();
      return {SubmitResult::Outcome::QueueFull, std::nullopt};
    }
  }
  {
    Stmt ins(writer_,
             "INSERT INTO jobs (id, process_id, status, message, request, config, tags, parent_id, "
             "particles, steps, created_ms, updated_ms) "
             "VALUES (?, ?, 'accepted', 'queued', ?, ?, ?, ?, ?, ?, ?, ?)");
    ins.bind(job.id).bind(job.process_id).bind(job.request.dump()).bind(job.config.dump())
        .bind(job.tags.dump()).bind(job.parent_id).bind(job.particles).bind(job.steps)
        .bind(now).bind(now).run();
  }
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
      auto r = existing_key();
      again.commit();
      if (r) return *r;
      throw StoreError("job store: idempotency key vanished during submit");
    }
  }
  auto stored = select_job(writer_, job.id);
  tx.commit();
  return {SubmitResult::Outcome::Created, std::move(stored)};
}

std::optional<JobRecord> SqliteJobStore::get(const std::string& id) {
  Reader r(*this);
  return select_job(r.db(), id);
}

ListPage SqliteJobStore::list(const ListQuery& query) {
  std::string sql = std::string("SELECT ") + kColumns + " FROM jobs WHERE 1 = 1";
  if (query.before_seq) sql += " AND seq < ?";
  if (!query.statuses.empty()) {
    sql += " AND status IN (";
    for (size_t i = 0; i < query.statuses.size(); ++i) sql += i ? ", ?" : "?";
    sql += ")";
  }
  if (query.process_id) sql += " AND process_id = ?";
  sql += " ORDER BY seq DESC LIMIT ?";
  const int limit = std::max(1, query.limit);

  Reader r(*this);
  Stmt s(r.db(), sql);
  if (query.before_seq) s.bind(*query.before_seq);
  for (auto st : query.statuses) s.bind(to_string(st));
  if (query.process_id) s.bind(*query.process_id);
  s.bind(limit + 1);  // one more than asked tells whether a next page exists
  ListPage page;
  while (s.step()) page.jobs.push_back(read_row(s));
  if (static_cast<int>(page.jobs.size()) > limit) {
    page.jobs.resize(static_cast<size_t>(limit));
    page.next_before = page.jobs.back().seq;
  }
  return page;
}

std::optional<JobRecord> SqliteJobStore::request_cancel(const std::string& id) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Transaction tx(writer_);
  Stmt a(writer_,
         "UPDATE jobs SET status = 'dismissed', message = 'dismissed before it started', "
         "cancel_requested = 1, finished_ms = ?, updated_ms = ? "
         "WHERE id = ? AND status = 'accepted'");
  a.bind(now).bind(now).bind(id).run();
  Stmt b(writer_,
         "UPDATE jobs SET cancel_requested = 1, message = 'cancelling', updated_ms = ? "
         "WHERE id = ? AND status = 'running' AND cancel_requested = 0");
  b.bind(now).bind(id).run();
  auto job = select_job(writer_, id);
  tx.commit();
  return job;
}

std::optional<JobRecord> SqliteJobStore::claim(const std::string& worker, Millis lease_ms) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Transaction tx(writer_);
  // PostgreSQL: the same statement with "FOR UPDATE SKIP LOCKED" in the subquery.
  Stmt s(writer_,
         std::string("UPDATE jobs SET status = 'running', worker = ?, lease_until_ms = ?, "
                     "started_ms = COALESCE(started_ms, ?), updated_ms = ?, "
                     "attempts = attempts + 1, "
                     "message = CASE WHEN attempts > 0 THEN 'resuming from checkpoint' "
                     "ELSE 'starting' END "
                     "WHERE id = (SELECT id FROM jobs WHERE status = 'accepted' "
                     "ORDER BY seq LIMIT 1) RETURNING ") + kColumns);
  s.bind(worker).bind(now + lease_ms).bind(now).bind(now);
  std::optional<JobRecord> job;
  if (s.step()) job = read_row(s);
  s.run();
  tx.commit();
  return job;
}

LeaseState SqliteJobStore::heartbeat(const std::string& id, const std::string& worker,
                                     Millis lease_ms, const ProgressUpdate& u) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Stmt s(writer_,
         "UPDATE jobs SET lease_until_ms = ?, updated_ms = ?, progress = ?, "
         "message = CASE WHEN cancel_requested = 1 THEN 'cancelling' ELSE ? END, "
         "sim = COALESCE(?, sim), eta_seconds = ?, wall_seconds = ? "
         "WHERE id = ? AND worker = ? AND status = 'running' RETURNING cancel_requested");
  s.bind(now + lease_ms).bind(now).bind(u.progress).bind(u.message)
      .bind(u.sim.is_null() ? std::optional<std::string>() : u.sim.dump())
      .bind(u.eta_seconds).bind(u.wall_seconds).bind(id).bind(worker);
  LeaseState state;
  if (s.step()) {
    state.held = true;
    state.cancel_requested = s.i64(0) != 0;
  }
  s.run();
  return state;
}

bool SqliteJobStore::finish(const std::string& id, const std::string& worker, const Outcome& o) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Stmt s(writer_,
         "UPDATE jobs SET status = ?, message = ?, failure_kind = ?, failure_reason = ?, "
         "progress = COALESCE(?, progress), sim = COALESCE(?, sim), "
         "eta_seconds = CASE WHEN ? = 'successful' THEN 0 ELSE NULL END, "
         "wall_seconds = ?, finished_ms = ?, updated_ms = ?, lease_until_ms = NULL "
         "WHERE id = ? AND worker = ? AND status = 'running'");
  s.bind(to_string(o.status)).bind(o.message).bind(o.failure_kind).bind(o.failure_reason)
      .bind(o.progress).bind(o.sim.is_null() ? std::optional<std::string>() : o.sim.dump())
      .bind(to_string(o.status)).bind(o.wall_seconds).bind(now).bind(now).bind(id).bind(worker)
      .run();
  return sqlite3_changes(writer_) > 0;
}

namespace {
// Back to the queue, or dismissed when a cancel is pending. `where` selects the rows.
const char* const kRequeue =
    "UPDATE jobs SET "
    "status = CASE WHEN cancel_requested = 1 THEN 'dismissed' ELSE 'accepted' END, "
    "message = CASE WHEN cancel_requested = 1 THEN 'dismissed' ELSE ? END, "
    "finished_ms = CASE WHEN cancel_requested = 1 THEN ? ELSE NULL END, "
    "updated_ms = ?, worker = NULL, lease_until_ms = NULL, eta_seconds = NULL ";
}  // namespace

bool SqliteJobStore::release(const std::string& id, const std::string& worker,
                             const std::string& message, double wall_seconds) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Stmt s(writer_, std::string(kRequeue) +
                      ", wall_seconds = ? WHERE id = ? AND worker = ? AND status = 'running'");
  s.bind(message).bind(now).bind(now).bind(wall_seconds).bind(id).bind(worker).run();
  return sqlite3_changes(writer_) > 0;
}

int SqliteJobStore::requeue_expired(Millis now) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  Stmt s(writer_, std::string(kRequeue) + "WHERE status = 'running' AND lease_until_ms < ?");
  s.bind("worker lost; re-queued to resume from its last checkpoint").bind(now).bind(now).bind(now)
      .run();
  return sqlite3_changes(writer_);
}

int SqliteJobStore::requeue_all_running(const std::string& message) {
  std::lock_guard<std::mutex> lock(write_mutex_);
  const Millis now = now_ms();
  Stmt s(writer_, std::string(kRequeue) + "WHERE status = 'running'");
  s.bind(message).bind(now).bind(now).run();
  return sqlite3_changes(writer_);
}

QueueCounts SqliteJobStore::counts() {
  Reader r(*this);
  Stmt s(r.db(),
         "SELECT status, count(*) FROM jobs WHERE status IN ('accepted', 'running') "
         "GROUP BY status");
  QueueCounts c;
  while (s.step()) (s.text(0) == "accepted" ? c.accepted : c.running) = static_cast<long>(s.i64(1));
  return c;
}

}  // namespace sphdrop::jobs
