#include "jobs/pg_job_store.h"

#include "jobs/job_row.h"
#include "jobs/log.h"
#include "jobs/pg_connection.h"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <utility>

namespace sphdrop::jobs {

namespace {

using Clock = std::chrono::steady_clock;
using pg::Params;
using pg::Result;

// The same numbered steps as the SQLite store (sqlite_job_store.cpp), in PostgreSQL's types.
struct Migration {
  int version;
  const char* description;
  const char* sql;
};

const Migration kMigrations[] = {
    {1, "jobs and idempotency keys", R"SQL(
CREATE TABLE jobs (
  seq              bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  id               text    NOT NULL UNIQUE,
  process_id       text    NOT NULL,
  status           text    NOT NULL
                   CHECK (status IN ('accepted','running','successful','failed','dismissed')),
  message          text    NOT NULL DEFAULT '',
  request          jsonb   NOT NULL,
  config           jsonb   NOT NULL,
  tags             jsonb   NOT NULL DEFAULT '{}',
  parent_id        text,
  particles        bigint  NOT NULL,
  steps            bigint  NOT NULL,
  created          timestamptz NOT NULL DEFAULT now(),
  updated          timestamptz NOT NULL DEFAULT now(),
  started          timestamptz,
  finished         timestamptz,
  progress         integer NOT NULL DEFAULT 0,
  sim              jsonb,
  eta_seconds      double precision,
  wall_seconds     double precision NOT NULL DEFAULT 0,
  failure_kind     text,
  failure_reason   text,
  cancel_requested boolean NOT NULL DEFAULT false,
  attempts         integer NOT NULL DEFAULT 0,
  worker           text,
  lease_until      timestamptz
);
CREATE INDEX jobs_status_seq ON jobs (status, seq);
CREATE TABLE idempotency_keys (
  principal    text NOT NULL,
  idem_key     text NOT NULL,
  request_hash text NOT NULL,
  job_id       text NOT NULL REFERENCES jobs (id),
  created      timestamptz NOT NULL DEFAULT now(),
  PRIMARY KEY (principal, idem_key)
);
)SQL"},
    {2, "owners, sweeps, tombstones, claim history", R"SQL(
ALTER TABLE jobs ADD COLUMN owner text NOT NULL DEFAULT 'anonymous';
ALTER TABLE jobs ADD COLUMN sweep_id text;
UPDATE jobs SET owner = k.principal FROM idempotency_keys k WHERE k.job_id = jobs.id;
CREATE INDEX jobs_owner_status ON jobs (owner, status);
CREATE INDEX jobs_sweep ON jobs (sweep_id) WHERE sweep_id IS NOT NULL;
CREATE INDEX jobs_finished ON jobs (finished) WHERE finished IS NOT NULL;
CREATE TABLE tombstones (
  id      text PRIMARY KEY,
  owner   text NOT NULL,
  removed timestamptz NOT NULL DEFAULT now(),
  reason  text NOT NULL
);
CREATE TABLE claims (
  n       bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
  job_id  text    NOT NULL,
  attempt integer NOT NULL,
  worker  text    NOT NULL,
  claimed timestamptz NOT NULL DEFAULT now(),
  ended   timestamptz,
  how     text,
  UNIQUE (job_id, attempt)
);
INSERT INTO claims (job_id, attempt, worker, claimed)
  SELECT id, attempts, COALESCE(worker, 'unknown'), updated FROM jobs WHERE status = 'running';
)SQL"},
};
constexpr int kSchemaVersion = 2;

// pg_advisory_xact_lock(kLockSpace, n): submissions (limits and keys exact), migrations.
constexpr const char* kSubmitLock = "SELECT pg_advisory_xact_lock(1936746596, 1)";
constexpr const char* kMigrateLock = "SELECT pg_advisory_xact_lock(1936746596, 2)";
constexpr const char* kChannel = "sphdrop_jobs_submitted";

/// Milliseconds since the epoch of a timestamptz column (truncated: the store keeps
/// microseconds, records carry milliseconds, and bounds compare on the truncated value).
std::string ms(const std::string& column) {
  return "floor(extract(epoch from " + column + ") * 1000)::bigint";
}
std::string ms_interval(const std::string& placeholder) {
  return "(" + placeholder + "::bigint * interval '1 millisecond')";
}

std::string columns(const std::string& t = "") {
  const std::string p = t.empty() ? "" : t + ".";
  return p + "seq, " + p + "id, " + p + "process_id, " + p + "status, " + p + "message, " + p +
         "request::text, " + p + "config::text, " + p + "tags::text, " + p + "parent_id, " + p +
         "particles, " + p + "steps, " + ms(p + "created") + ", " + ms(p + "updated") + ", " +
         ms(p + "started") + ", " + ms(p + "finished") + ", " + p + "progress, " + p +
         "sim::text, " + p + "eta_seconds, " + p + "wall_seconds, " + p + "failure_kind, " + p +
         "failure_reason, " + p + "cancel_requested, " + p + "attempts, " + p + "worker, " +
         ms(p + "lease_until") + ", " + p + "owner, " + p + "sweep_id";
}

/// Row `row` of a result, read by column (read_job_row).
struct RowOf {
  const Result& r;
  int row;
  bool is_null(int c) const { return r.is_null(row, c); }
  std::string text(int c) const { return r.text(row, c); }
  std::int64_t i64(int c) const { return r.i64(row, c); }
  double real(int c) const { return r.real(row, c); }
  bool flag(int c) const { return r.boolean(row, c); }
};

JobRecord read_row(const Result& s, int row) { return read_job_row(RowOf{s, row}); }

std::optional<JobRecord> first_row(const Result& r) {
  if (r.rows() == 0) return std::nullopt;
  return read_row(r, 0);
}

std::optional<std::string> json_or_null(const json& j) {
  if (j.is_null()) return std::nullopt;
  return j.dump();
}

// An accepted job that claim() may take: no unfinished children (a sweep waits for them).
std::string claimable(const std::string& t) {
  return t + ".status = 'accepted' AND NOT EXISTS (SELECT 1 FROM jobs c WHERE c.sweep_id = " + t +
         ".id AND c.status IN ('accepted', 'running'))";
}

// Back to the queue, or dismissed when a cancel is pending; $1 is the message.
const char* const kRequeueSet =
    "status = CASE WHEN jobs.cancel_requested THEN 'dismissed' ELSE 'accepted' END, "
    "message = CASE WHEN jobs.cancel_requested THEN 'dismissed' ELSE $1 END, "
    "finished = CASE WHEN jobs.cancel_requested THEN now() ELSE NULL END, "
    "updated = now(), worker = NULL, lease_until = NULL, eta_seconds = NULL";


/// The connection of a transaction in progress; rollback() ends it early.
class Tx {
 public:
  explicit Tx(pg::Connection& c) : c_(c) {}
  Result exec(const std::string& sql, const Params& p = {}) { return c_.exec(sql, p); }
  void rollback() {
    c_.exec("ROLLBACK");
    done_ = true;
  }
  bool done() const { return done_; }

 private:
  pg::Connection& c_;
  bool done_ = false;
};

}  // namespace

// --- connections -----------------------------------------------------------------------------

std::unique_ptr<pg::Connection> PgJobStore::connect() {
  return std::make_unique<pg::Connection>(conninfo_, options_.statement_timeout,
                                          options_.application_name);
}

std::unique_ptr<pg::Connection> PgJobStore::borrow() {
  std::unique_ptr<pg::Connection> c;
  {
    std::unique_lock<std::mutex> lock(pool_mutex_);
    const bool got = pool_cv_.wait_for(lock, options_.borrow_timeout, [&] {
      return !idle_.empty() || lent_ < options_.pool_size;
    });
    if (!got) throw StoreError("job store: every PostgreSQL connection is busy; retry later");
    if (!idle_.empty()) {
      c = std::move(idle_.back());
      idle_.pop_back();
    }
    ++lent_;
  }
  if (c && c->healthy()) return c;
  c.reset();
  // A new connection, unless the last attempt failed a moment ago: then fail fast.
  try {
    {
      std::lock_guard<std::mutex> lock(pool_mutex_);
      if (Clock::now() < next_connect_)
        throw StoreError("job store: PostgreSQL is unreachable; reconnecting");
    }
    c = connect();
    std::lock_guard<std::mutex> lock(pool_mutex_);
    if (reported_down_) log_line("store", "PostgreSQL connection restored");
    reported_down_ = false;
    backoff_ = std::chrono::milliseconds(0);
    return c;
  } catch (const StoreError& e) {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    --lent_;
    pool_cv_.notify_one();
    if (dynamic_cast<const pg::PgError*>(&e)) {
      backoff_ = std::min(options_.max_backoff, std::max(std::chrono::milliseconds(100), backoff_ * 2));
      next_connect_ = Clock::now() + backoff_;
      // (before the store is open, whoever opens it reports; see open_store)
      if (!reported_down_ && opened_)
        log_line("store", std::string(e.what()) + "; retrying with back-off up to " +
                              std::to_string(options_.max_backoff.count()) + " ms");
      reported_down_ = true;
    }
    throw;
  }
}

void PgJobStore::give_back(std::unique_ptr<pg::Connection> c) {
  std::lock_guard<std::mutex> lock(pool_mutex_);
  --lent_;
  if (c && c->healthy()) idle_.push_back(std::move(c));
  pool_cv_.notify_one();
}

/// A pooled connection for the duration of one call.
class PgJobStore::Lend {
 public:
  explicit Lend(PgJobStore& store) : store_(store), c_(store.borrow()) {}
  ~Lend() { store_.give_back(std::move(c_)); }
  Lend(const Lend&) = delete;
  Lend& operator=(const Lend&) = delete;
  pg::Connection& operator*() { return *c_; }
  pg::Connection* operator->() { return c_.get(); }

 private:
  PgJobStore& store_;
  std::unique_ptr<pg::Connection> c_;
};

/// Runs body(Tx&) between BEGIN and COMMIT; a serialization failure or deadlock rolls back and
/// runs it again (up to three times), anything else rolls back and throws.
template <class F>
auto PgJobStore::in_transaction(F&& body) {
  for (int attempt = 1;; ++attempt) {
    Lend c(*this);
    Tx tx(*c);
    try {
      c->exec("BEGIN");
      auto out = body(tx);
      if (!tx.done()) c->exec("COMMIT");
      return out;
    } catch (const pg::PgError& e) {
      if (e.failure() != pg::Failure::Connection && !tx.done()) {
        try {
          c->exec("ROLLBACK");
        } catch (const StoreError&) {
        }
      }
      if (e.failure() == pg::Failure::Retryable && attempt < 3) continue;
      throw;
    }
  }
}

/// Runs a read; when the pooled connection turns out dead, once more on a fresh one.
template <class F>
auto PgJobStore::read(F&& body) {
  for (int attempt = 1;; ++attempt) {
    try {
      Lend c(*this);
      return body(*c);
    } catch (const pg::PgError& e) {
      if (e.failure() == pg::Failure::Connection && attempt < 2) continue;
      throw;
    }
  }
}

// --- set-up ----------------------------------------------------------------------------------

PgJobStore::PgJobStore(std::string conninfo, PgStoreOptions options)
    : conninfo_(std::move(conninfo)), options_(std::move(options)) {
  options_.pool_size = std::max(1, options_.pool_size);
  in_transaction([&](Tx& tx) {
    tx.exec(kMigrateLock);
    tx.exec("CREATE TABLE IF NOT EXISTS schema_migrations (version integer PRIMARY KEY, "
            "description text NOT NULL, applied timestamptz NOT NULL DEFAULT now())");
    const int current =
        static_cast<int>(tx.exec("SELECT COALESCE(max(version), 0) FROM schema_migrations").i64(0, 0));
    if (current > kSchemaVersion)
      throw StoreError("job store: the database has schema version " + std::to_string(current) +
                       ", newer than this sphdrop understands (" + std::to_string(kSchemaVersion) +
                       "); run a newer sphdrop");
    for (const auto& m : kMigrations) {
      if (m.version <= current) continue;
      tx.exec(m.sql);
      tx.exec("INSERT INTO schema_migrations (version, description) VALUES ($1, $2)",
              Params().add(m.version).add(m.description));
    }
    return 0;
  });
  opened_ = true;
}

PgJobStore::~PgJobStore() {
  stopping_ = true;
  if (wake_pipe_[1] >= 0) {
    const char x = 1;
    [[maybe_unused]] auto n = ::write(wake_pipe_[1], &x, 1);
  }
  if (listen_thread_.joinable()) listen_thread_.join();
  for (int fd : wake_pipe_)
    if (fd >= 0) ::close(fd);
}

std::string PgJobStore::describe() const {
  const std::string r = pg::redact(conninfo_);
  return pg::is_postgres_uri(conninfo_) ? r : "postgresql:" + r;
}

int PgJobStore::schema_version() {
  return read([](pg::Connection& c) {
    return static_cast<int>(c.exec("SELECT max(version) FROM schema_migrations").i64(0, 0));
  });
}

// --- notifications ---------------------------------------------------------------------------

void PgJobStore::set_submit_listener(std::function<void()> listener) {
  {
    std::lock_guard<std::mutex> lock(listener_mutex_);
    listener_ = std::move(listener);
  }
  if (listen_thread_.joinable()) return;
  if (::pipe2(wake_pipe_, O_CLOEXEC | O_NONBLOCK) != 0)
    throw StoreError("job store: cannot create the listener's wake-up pipe");
  listen_thread_ = std::thread([this] { listen_loop(); });
  // Submissions from now on are heard: wait (briefly) until LISTEN is in place.
  std::unique_lock<std::mutex> lock(listener_mutex_);
  listening_cv_.wait_for(lock, options_.borrow_timeout, [&] { return listening_; });
}

void PgJobStore::listen_loop() {
  auto fire = [this] {
    std::function<void()> l;
    {
      std::lock_guard<std::mutex> lock(listener_mutex_);
      l = listener_;
    }
    if (l) l();
  };
  // Sleeps up to `d`; false when the store is being destroyed.
  auto pause = [this](std::chrono::milliseconds d) {
    pollfd p{wake_pipe_[0], POLLIN, 0};
    ::poll(&p, 1, static_cast<int>(d.count()));
    return !stopping_;
  };
  std::chrono::milliseconds backoff(100);
  bool connected_before = false;
  while (!stopping_) {
    try {
      auto c = connect();
      c->exec(std::string("LISTEN ") + kChannel);
      {
        std::lock_guard<std::mutex> lock(listener_mutex_);
        listening_ = true;
      }
      listening_cv_.notify_all();
      backoff = std::chrono::milliseconds(100);
      if (connected_before) fire();  // a submission may have come while we were away
      connected_before = true;
      while (!stopping_) {
        pollfd p[2] = {{c->socket(), POLLIN, 0}, {wake_pipe_[0], POLLIN, 0}};
        const int n = ::poll(p, 2, 5000);
        if (stopping_) return;
        if (n > 0 && (p[0].revents & (POLLIN | POLLHUP | POLLERR))) {
          if (!c->take_notifications().empty()) fire();
        } else if (n == 0 && !c->healthy()) {
          break;
        }
      }
    } catch (const StoreError&) {
      // logged by the pool when statements fail too; keep trying quietly
    }
    if (!pause(backoff)) return;
    backoff = std::min(options_.max_backoff, backoff * 2);
  }
}

// --- submission ------------------------------------------------------------------------------

namespace {

void insert_job(Tx& tx, const NewJob& job, const std::string& owner,
                const std::optional<std::string>& sweep_id);

}  // namespace

SubmitResult PgJobStore::submit(const NewJob& job, const SubmitLimits& limits) {
  return submit_sweep_or_job(job, nullptr, limits);
}

SubmitResult PgJobStore::submit_sweep(const NewJob& sweep, const std::vector<NewJob>& children,
                                      const SubmitLimits& limits) {
  return submit_sweep_or_job(sweep, &children, limits);
}

SubmitResult PgJobStore::submit_sweep_or_job(const NewJob& job, const std::vector<NewJob>* children,
                                             const SubmitLimits& limits) {
  if (job.owner.empty()) throw std::invalid_argument("job store: a job needs an owner");
  const std::string select_job = "SELECT " + columns() + " FROM jobs WHERE id = $1";
  auto existing_key = [&](Tx& tx) -> std::optional<SubmitResult> {
    if (!job.idempotency) return std::nullopt;
    const Result k = tx.exec(
        "SELECT request_hash, job_id FROM idempotency_keys WHERE principal = $1 AND idem_key = $2",
        Params().add(job.idempotency->principal).add(job.idempotency->key));
    if (k.rows() == 0) return std::nullopt;
    SubmitResult r;
    if (k.text(0, 0) != job.idempotency->request_hash) {
      r.outcome = SubmitResult::Outcome::KeyConflict;
    } else {
      r.outcome = SubmitResult::Outcome::Replayed;
      r.job = first_row(tx.exec(select_job, Params().add(k.text(0, 1))));
    }
    return r;
  };
  return in_transaction([&](Tx& tx) -> SubmitResult {
    // One submission at a time: the limits below and the key are then exact across nodes.
    tx.exec(kSubmitLock);
    if (job.idempotency) {
      tx.exec("DELETE FROM idempotency_keys WHERE created < now() - " + ms_interval("$1"),
              Params().add(options_.key_retention_ms));
      if (auto r = existing_key(tx)) return *r;
    }
    const long adding = 1 + (children ? static_cast<long>(children->size()) : 0);
    const Result c = tx.exec(
        "SELECT count(*) FILTER (WHERE status = 'accepted'), "
        "count(*) FILTER (WHERE status = 'accepted' AND owner = $1), "
        "count(*) FILTER (WHERE status IN ('accepted', 'running') AND owner = $1) "
        "FROM jobs WHERE status IN ('accepted', 'running')",
        Params().add(job.owner));
    auto over = [&](long limit, int col) { return limit > 0 && c.i64(0, col) + adding > limit; };
    std::optional<SubmitResult::Outcome> refused;
    if (over(limits.max_queued, 0)) refused = SubmitResult::Outcome::QueueFull;
    else if (over(limits.owner_max_queued, 1)) refused = SubmitResult::Outcome::OwnerQueuedQuota;
    else if (over(limits.owner_max_active, 2)) refused = SubmitResult::Outcome::OwnerActiveQuota;
    if (refused) {
      tx.rollback();
      return {*refused, std::nullopt};
    }
    insert_job(tx, job, job.owner, std::nullopt);
    if (children)
      for (const auto& child : *children) insert_job(tx, child, job.owner, job.id);
    if (job.idempotency) {
      const Result k = tx.exec(
          "INSERT INTO idempotency_keys (principal, idem_key, request_hash, job_id) "
          "VALUES ($1, $2, $3, $4) ON CONFLICT (principal, idem_key) DO NOTHING",
          Params().add(job.idempotency->principal).add(job.idempotency->key)
              .add(job.idempotency->request_hash).add(job.id));
      if (k.affected() == 0) throw StoreError("job store: idempotency key taken during submit");
    }
    // delivered to every listening node when (and only if) this transaction commits
    tx.exec("SELECT pg_notify($1, $2)", Params().add(kChannel).add(job.id));
    return {SubmitResult::Outcome::Created, first_row(tx.exec(select_job, Params().add(job.id)))};
  });
}

namespace {

void insert_job(Tx& tx, const NewJob& job, const std::string& owner,
                const std::optional<std::string>& sweep_id) {
  tx.exec("INSERT INTO jobs (id, process_id, status, message, request, config, tags, parent_id, "
          "particles, steps, owner, sweep_id) VALUES ($1, $2, 'accepted', 'queued', $3::jsonb, "
          "$4::jsonb, $5::jsonb, $6, $7, $8, $9, $10)",
          Params().add(job.id).add(job.process_id).add(job.request.dump()).add(job.config.dump())
              .add(job.tags.dump()).add(job.parent_id).add(job.particles).add(job.steps)
              .add(owner).add(sweep_id));
}

}  // namespace

// --- reads -----------------------------------------------------------------------------------

std::optional<JobRecord> PgJobStore::get(const std::string& id, const Viewer& viewer) {
  auto job = read([&](pg::Connection& c) {
    return first_row(c.exec("SELECT " + columns() + " FROM jobs WHERE id = $1", Params().add(id)));
  });
  if (job && !viewer.sees(job->owner)) return std::nullopt;
  return job;
}

ListPage PgJobStore::list(const ListQuery& q) {
  Params p;
  std::string sql = "SELECT " + columns() + " FROM jobs WHERE true";
  if (!q.viewer.admin) sql += " AND owner = " + p.next(q.viewer.principal);
  if (q.before_seq) sql += " AND seq < " + p.next(*q.before_seq);
  if (!q.statuses.empty()) {
    std::vector<std::string> names;
    for (auto st : q.statuses) names.emplace_back(to_string(st));
    p.add_array(names);
    sql += " AND status = ANY($" + std::to_string(p.size()) + "::text[])";
  }
  if (q.process_id) sql += " AND process_id = " + p.next(*q.process_id);
  if (q.sweep_id) sql += " AND sweep_id = " + p.next(*q.sweep_id);
  if (q.created_after) sql += " AND created >= to_timestamp(" + p.next(*q.created_after) + "::float8 / 1000)";
  if (q.created_before)  // inclusive of the whole millisecond
    sql += " AND created < to_timestamp((" + p.next(*q.created_before) + "::float8 + 1) / 1000)";
  const std::string run_s = "extract(epoch from COALESCE(finished, now()) - started)";
  if (q.min_duration_seconds)
    sql += " AND started IS NOT NULL AND " + run_s + " >= " + p.next(*q.min_duration_seconds) + "::float8";
  if (q.max_duration_seconds)
    sql += " AND started IS NOT NULL AND " + run_s + " <= " + p.next(*q.max_duration_seconds) + "::float8";
  const int limit = std::max(1, q.limit);
  sql += " ORDER BY seq DESC LIMIT " + p.next(limit + 1);  // one more: is there a next page?
  ListPage page;
  read([&](pg::Connection& c) {
    const Result r = c.exec(sql, p);
    page.jobs.clear();
    for (int i = 0; i < r.rows(); ++i) page.jobs.push_back(read_row(r, i));
    return 0;
  });
  if (static_cast<int>(page.jobs.size()) > limit) {
    page.jobs.resize(static_cast<size_t>(limit));
    page.next_before = page.jobs.back().seq;
  }
  return page;
}

std::optional<Tombstone> PgJobStore::tombstone(const std::string& id, const Viewer& viewer) {
  auto t = read([&](pg::Connection& c) -> std::optional<Tombstone> {
    const Result r = c.exec("SELECT id, owner, " + ms("removed") + ", reason FROM tombstones WHERE id = $1",
                            Params().add(id));
    if (r.rows() == 0) return std::nullopt;
    return Tombstone{r.text(0, 0), r.text(0, 1), r.i64(0, 2), r.text(0, 3)};
  });
  if (t && !viewer.sees(t->owner)) return std::nullopt;
  return t;
}

std::optional<long> PgJobStore::queue_position(const std::string& id, const Viewer& viewer) {
  return read([&](pg::Connection& c) -> std::optional<long> {
    const Result r = c.exec(
        "SELECT j.owner, (SELECT count(*) FROM jobs a WHERE a.process_id = j.process_id AND "
        "a.seq < j.seq AND " + claimable("a") + ") + 1 FROM jobs j WHERE j.id = $1 AND " +
            claimable("j"),
        Params().add(id));
    if (r.rows() == 0 || !viewer.sees(r.text(0, 0))) return std::nullopt;
    return static_cast<long>(r.i64(0, 1));
  });
}

JobCounts PgJobStore::count(const CountQuery& q) {
  Params p;
  std::string sql = "SELECT status, count(*) FROM jobs WHERE true";
  if (q.active_only) sql += " AND status IN ('accepted', 'running')";
  if (q.owner) sql += " AND owner = " + p.next(*q.owner);
  if (q.sweep_id) sql += " AND sweep_id = " + p.next(*q.sweep_id);
  sql += " GROUP BY status";
  return read([&](pg::Connection& c) {
    const Result r = c.exec(sql, p);
    JobCounts out;
    for (int i = 0; i < r.rows(); ++i) {
      const long n = static_cast<long>(r.i64(i, 1));
      switch (parse_status(r.text(i, 0)).value_or(JobStatus::Failed)) {
        case JobStatus::Accepted: out.accepted = n; break;
        case JobStatus::Running: out.running = n; break;
        case JobStatus::Successful: out.successful = n; break;
        case JobStatus::Failed: out.failed = n; break;
        case JobStatus::Dismissed: out.dismissed = n; break;
      }
    }
    return out;
  });
}

std::vector<ClaimRecord> PgJobStore::claim_history(const std::optional<std::string>& job_id) {
  Params p;
  std::string sql = "SELECT job_id, attempt, worker, " + ms("claimed") + ", " + ms("ended") +
                    ", COALESCE(how, '') FROM claims";
  if (job_id) sql += " WHERE job_id = " + p.next(*job_id);
  sql += " ORDER BY n";
  return read([&](pg::Connection& c) {
    const Result r = c.exec(sql, p);
    std::vector<ClaimRecord> out;
    for (int i = 0; i < r.rows(); ++i)
      out.push_back({r.text(i, 0), static_cast<int>(r.i64(i, 1)), r.text(i, 2), r.i64(i, 3),
                     r.opt_i64(i, 4), r.text(i, 5)});
    return out;
  });
}

// --- changes on behalf of clients ------------------------------------------------------------

std::optional<JobRecord> PgJobStore::request_cancel(const std::string& id, const Viewer& viewer) {
  return in_transaction([&](Tx& tx) -> std::optional<JobRecord> {
    const Result o = tx.exec("SELECT owner FROM jobs WHERE id = $1 FOR UPDATE", Params().add(id));
    if (o.rows() == 0 || !viewer.sees(o.text(0, 0))) {
      tx.rollback();
      return std::nullopt;
    }
    // the job itself and, for a sweep, its children
    tx.exec("UPDATE jobs SET status = 'dismissed', message = 'dismissed before it started', "
            "cancel_requested = true, finished = now(), updated = now() "
            "WHERE (id = $1 OR sweep_id = $1) AND status = 'accepted'",
            Params().add(id));
    tx.exec("UPDATE jobs SET cancel_requested = true, message = 'cancelling', updated = now() "
            "WHERE (id = $1 OR sweep_id = $1) AND status = 'running' AND NOT cancel_requested",
            Params().add(id));
    return first_row(tx.exec("SELECT " + columns() + " FROM jobs WHERE id = $1", Params().add(id)));
  });
}

namespace {

/// Deletes the jobs' rows and leaves their tombstones (owners[i] for ids[i]).
void bury(Tx& tx, const std::vector<std::string>& ids,
          const std::vector<std::string>& owners, const char* reason) {
  Params p;
  p.add_array(ids);
  tx.exec("DELETE FROM idempotency_keys WHERE job_id = ANY($1::text[])", p);
  tx.exec("DELETE FROM claims WHERE job_id = ANY($1::text[])", p);
  tx.exec("DELETE FROM jobs WHERE id = ANY($1::text[])", p);
  p.add_array(owners).add(reason);
  tx.exec("INSERT INTO tombstones (id, owner, reason) "
          "SELECT i, o, $3 FROM unnest($1::text[], $2::text[]) AS t (i, o) "
          "ON CONFLICT (id) DO NOTHING",
          p);
}

}  // namespace

RemoveResult PgJobStore::remove(const std::string& id, const Viewer& viewer) {
  return in_transaction([&](Tx& tx) -> RemoveResult {
    RemoveResult out;
    const Result j = tx.exec("SELECT owner, status FROM jobs WHERE id = $1 FOR UPDATE", Params().add(id));
    if (j.rows() == 0 || !viewer.sees(j.text(0, 0))) {
      tx.rollback();
      return out;  // NotFound
    }
    const Result children =
        tx.exec("SELECT id, status FROM jobs WHERE sweep_id = $1 ORDER BY seq FOR UPDATE", Params().add(id));
    bool all_final = is_final(parse_status(j.text(0, 1)).value_or(JobStatus::Failed));
    out.removed.push_back(id);
    for (int i = 0; i < children.rows(); ++i) {
      out.removed.push_back(children.text(i, 0));
      if (!is_final(parse_status(children.text(i, 1)).value_or(JobStatus::Failed))) all_final = false;
    }
    if (!all_final) {
      tx.rollback();
      out.removed.clear();
      out.outcome = RemoveResult::Outcome::NotFinal;
      return out;
    }
    bury(tx, out.removed, std::vector<std::string>(out.removed.size(), j.text(0, 0)), "removed");
    out.outcome = RemoveResult::Outcome::Removed;
    return out;
  });
}

std::vector<std::string> PgJobStore::purge_finished(Millis finished_before, int limit) {
  return in_transaction([&](Tx& tx) {
    // final jobs, but no point of a sweep that is still collecting its children
    const Result r = tx.exec(
        "SELECT id, owner FROM jobs WHERE status IN ('successful', 'failed', 'dismissed') "
        "AND finished < to_timestamp($1::float8 / 1000) AND (sweep_id IS NULL OR NOT EXISTS "
        "(SELECT 1 FROM jobs p WHERE p.id = jobs.sweep_id AND p.status IN ('accepted', 'running'))) "
        "ORDER BY finished, seq LIMIT $2 FOR UPDATE SKIP LOCKED",
        Params().add(finished_before).add(std::max(1, limit)));
    std::vector<std::string> ids, owners;
    for (int i = 0; i < r.rows(); ++i) {
      ids.push_back(r.text(i, 0));
      owners.push_back(r.text(i, 1));
    }
    if (!ids.empty()) bury(tx, ids, owners, "retention");
    return ids;
  });
}

int PgJobStore::forget_tombstones(Millis removed_before) {
  return read([&](pg::Connection& c) {
    return static_cast<int>(
        c.exec("DELETE FROM tombstones WHERE removed < to_timestamp($1::float8 / 1000)",
               Params().add(removed_before))
            .affected());
  });
}

// --- workers ---------------------------------------------------------------------------------

std::optional<JobRecord> PgJobStore::claim(const ClaimRequest& request) {
  Params p;
  p.add(request.worker).add(static_cast<std::int64_t>(request.lease_ms));
  std::string which = claimable("j");
  if (!request.processes.empty()) {
    p.add_array(request.processes);
    which += " AND j.process_id = ANY($3::text[])";
  }
  // One statement: the row lock of SKIP LOCKED, the claim and its history record commit together.
  const std::string sql =
      "WITH claimed AS (UPDATE jobs SET status = 'running', worker = $1, "
      "lease_until = now() + " + ms_interval("$2") + ", started = COALESCE(started, now()), "
      "updated = now(), attempts = attempts + 1, "
      "message = CASE WHEN attempts > 0 THEN 'resuming from checkpoint' ELSE 'starting' END "
      "WHERE id = (SELECT j.id FROM jobs j WHERE " + which +
      " ORDER BY j.seq LIMIT 1 FOR UPDATE SKIP LOCKED) RETURNING *), "
      "history AS (INSERT INTO claims (job_id, attempt, worker) "
      "SELECT id, attempts, worker FROM claimed) "
      "SELECT " + columns("claimed") + " FROM claimed";
  return in_transaction([&](Tx& tx) { return first_row(tx.exec(sql, p)); });
}

LeaseState PgJobStore::heartbeat(const Lease& lease, Millis lease_ms, const ProgressUpdate& u) {
  Lend c(*this);
  const Result r = c->exec(
      "UPDATE jobs SET lease_until = now() + " + ms_interval("$1") + ", updated = now(), "
      "progress = $2, message = CASE WHEN cancel_requested THEN 'cancelling' ELSE $3 END, "
      "sim = COALESCE($4::jsonb, sim), eta_seconds = $5, wall_seconds = $6 "
      "WHERE id = $7 AND worker = $8 AND attempts = $9 AND status = 'running' "
      "RETURNING cancel_requested",
      Params().add(static_cast<std::int64_t>(lease_ms)).add(u.progress).add(u.message)
          .add(json_or_null(u.sim)).add(u.eta_seconds).add(u.wall_seconds).add(lease.job_id)
          .add(lease.worker).add(lease.attempt));
  LeaseState s;
  if (r.rows() > 0) {
    s.held = true;
    s.cancel_requested = r.boolean(0, 0);
  }
  return s;
}

bool PgJobStore::finish(const Lease& lease, const Outcome& o) {
  Lend c(*this);
  const Result r = c->exec(
      "WITH done AS (UPDATE jobs SET status = $1, message = $2, failure_kind = $3, "
      "failure_reason = $4, progress = COALESCE($5::integer, progress), "
      "sim = COALESCE($6::jsonb, sim), "
      "eta_seconds = CASE WHEN $1 = 'successful' THEN 0 ELSE NULL END, wall_seconds = $7, "
      "finished = now(), updated = now(), lease_until = NULL "
      "WHERE id = $8 AND worker = $9 AND attempts = $10 AND status = 'running' "
      "RETURNING id, attempts), "
      "closed AS (UPDATE claims SET ended = now(), how = $1 FROM done "
      "WHERE claims.job_id = done.id AND claims.attempt = done.attempts AND claims.ended IS NULL) "
      "SELECT count(*) FROM done",
      Params().add(to_string(o.status)).add(o.message).add(o.failure_kind).add(o.failure_reason)
          .add(o.progress).add(json_or_null(o.sim)).add(o.wall_seconds).add(lease.job_id)
          .add(lease.worker).add(lease.attempt));
  return r.i64(0, 0) > 0;
}

bool PgJobStore::release(const Lease& lease, const std::string& message, double wall_seconds) {
  Lend c(*this);
  const Result r = c->exec(
      std::string("WITH back AS (UPDATE jobs SET ") + kRequeueSet + ", wall_seconds = $2 "
      "WHERE id = $3 AND worker = $4 AND attempts = $5 AND status = 'running' "
      "RETURNING id, attempts), "
      "closed AS (UPDATE claims SET ended = now(), how = 'released' FROM back "
      "WHERE claims.job_id = back.id AND claims.attempt = back.attempts AND claims.ended IS NULL) "
      "SELECT count(*) FROM back",
      Params().add(message).add(wall_seconds).add(lease.job_id).add(lease.worker).add(lease.attempt));
  return r.i64(0, 0) > 0;
}

namespace {

// Re-queues the running jobs that `where` selects (over table jobs), closing their claims as
// `how`; $1 is the message. SKIP LOCKED: reapers on several nodes at once split the work.
std::string requeue_sql(const std::string& where, const std::string& how) {
  return "WITH gone AS (SELECT id, attempts FROM jobs WHERE status = 'running'" + where +
         " FOR UPDATE SKIP LOCKED), "
         "closed AS (UPDATE claims SET ended = now(), how = '" + how + "' FROM gone "
         "WHERE claims.job_id = gone.id AND claims.attempt = gone.attempts AND claims.ended IS NULL), "
         "back AS (UPDATE jobs SET " + kRequeueSet + " FROM gone WHERE jobs.id = gone.id RETURNING 1) "
         "SELECT count(*) FROM back";
}

}  // namespace

int PgJobStore::requeue_expired() {
  Lend c(*this);
  const int n = static_cast<int>(
      c->exec(requeue_sql(" AND lease_until < now()", "expired"),
              Params().add("worker lost; re-queued to resume from its last checkpoint"))
          .i64(0, 0));
  // idle workers on every node take the re-queued jobs now, not at their next poll
  if (n > 0) c->exec("SELECT pg_notify($1, 'requeued')", Params().add(kChannel));
  return n;
}

int PgJobStore::requeue_all_running(const std::string& message) {
  Lend c(*this);
  return static_cast<int>(c->exec(requeue_sql("", "requeued"), Params().add(message)).i64(0, 0));
}

}  // namespace sphdrop::jobs
