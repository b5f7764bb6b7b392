// SqliteJobStore beyond the shared contract: schema migration of existing databases, key expiry.
#include "jobs/sqlite_job_store.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>
#include <sqlite3.h>

using namespace sphdrop::jobs;
using sphdrop::testing::TempDir;

namespace {

// The schema exactly as sphdrop <= b6b9958 created it (PRAGMA user_version = 1, no migrations
// table), with one keyed job of token-2, one running job and one plain job.
const char* const kVersion1 = R"SQL(
CREATE TABLE jobs (
  seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT NULL UNIQUE, process_id TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('accepted','running','successful','failed','dismissed')),
  message TEXT NOT NULL DEFAULT '', request TEXT NOT NULL, config TEXT NOT NULL,
  tags TEXT NOT NULL DEFAULT '{}', parent_id TEXT, particles INTEGER NOT NULL,
  steps INTEGER NOT NULL, created_ms INTEGER NOT NULL, updated_ms INTEGER NOT NULL,
  started_ms INTEGER, finished_ms INTEGER, progress INTEGER NOT NULL DEFAULT 0, sim TEXT,
  eta_seconds REAL, wall_seconds REAL NOT NULL DEFAULT 0, failure_kind TEXT,
  failure_reason TEXT, cancel_requested INTEGER NOT NULL DEFAULT 0,
  attempts INTEGER NOT NULL DEFAULT 0, worker TEXT, lease_until_ms INTEGER);
CREATE INDEX jobs_status_seq ON jobs (status, seq);
CREATE TABLE idempotency_keys (
  principal TEXT NOT NULL, idem_key TEXT NOT NULL, request_hash TEXT NOT NULL,
  job_id TEXT NOT NULL REFERENCES jobs (id), created_ms INTEGER NOT NULL,
  PRIMARY KEY (principal, idem_key));
PRAGMA user_version = 1;
INSERT INTO jobs (id, process_id, status, request, config, particles, steps, created_ms, updated_ms)
  VALUES ('00000000000000a1', 'sph-drop', 'successful', '{}', '{}', 64, 100, 1000, 2000);
INSERT INTO idempotency_keys VALUES ('token-2', 'k1', 'h', '00000000000000a1', 1000);
INSERT INTO jobs (id, process_id, status, request, config, particles, steps, created_ms,
                  updated_ms, started_ms, attempts, worker, lease_until_ms)
  VALUES ('00000000000000a2', 'sph-drop', 'running', '{}', '{}', 64, 100, 1500, 2500, 2400, 1,
          'old-node/w0', 99999999999999);
INSERT INTO jobs (id, process_id, status, request, config, particles, steps, created_ms, updated_ms)
  VALUES ('00000000000000a3', 'sph-drop', 'accepted', '{}', '{}', 64, 100, 1600, 1600);
)SQL";

void run_sql(const std::filesystem::path& file, const char* sql) {
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open(file.c_str(), &db) == SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
  INFO((err ? err : ""));
  sqlite3_free(err);
  sqlite3_close(db);
  REQUIRE(rc == SQLITE_OK);
}

}  // namespace

TEST_CASE("a version-1 database is migrated in place at start and keeps its jobs", "[store]") {
  TempDir dir("migrate");
  const auto file = dir.path() / "jobs.db";
  run_sql(file, kVersion1);
  {
    SqliteJobStore store(file);
    CHECK(store.schema_version() == 2);
    const auto keyed = store.get("00000000000000a1", Viewer::all());
    REQUIRE(keyed);
    CHECK(keyed->owner == "token-2");  // from its idempotency key
    CHECK(keyed->status == JobStatus::Successful);
    CHECK(store.get("00000000000000a3", Viewer::all())->owner == "anonymous");
    CHECK(store.get("00000000000000a1", Viewer::of("token-2")));
    CHECK_FALSE(store.get("00000000000000a1", Viewer::of("anonymous")));

    // the job running under v1 has its claim on record and can be finished by its holder
    const auto running = store.get("00000000000000a2", Viewer::all());
    const auto history = store.claim_history(running->id);
    REQUIRE(history.size() == 1);
    CHECK(history[0].worker == "old-node/w0");
    CHECK(history[0].attempt == 1);
    CHECK_FALSE(history[0].ended);
    CHECK(store.requeue_all_running("re-queued at start-up") == 1);
    auto again = store.claim(ClaimRequest{"new-node/w0", 60000, {}});
    REQUIRE(again);
    CHECK(again->id == "00000000000000a2");
    CHECK(again->attempts == 2);
    CHECK(store.finish(lease_of(*again), Outcome{}));
  }
  SqliteJobStore reopened(file);  // a second start applies nothing again
  CHECK(reopened.schema_version() == 2);
  CHECK(reopened.claim_history(std::string("00000000000000a2")).size() == 2);
}

TEST_CASE("a database from a newer sphdrop is refused, not altered", "[store]") {
  TempDir dir("migrate");
  const auto file = dir.path() / "jobs.db";
  { SqliteJobStore store(file); }
  run_sql(file, "INSERT INTO schema_migrations VALUES (99, 'from the future', 0)");
  try {
    SqliteJobStore store(file);
    FAIL("opened a database of schema version 99");
  } catch (const StoreError& e) {
    CHECK(std::string(e.what()).find("schema version 99") != std::string::npos);
  }
}

TEST_CASE("idempotency keys expire after the retention period", "[store]") {
  TempDir dir("store");
  SqliteJobStore store(dir.path() / "jobs.db");
  NewJob a;
  a.id = "00000000000000d1";
  a.process_id = "sph-drop";
  a.request = json::object();
  a.config = json::object();
  a.idempotency = NewJob::Key{"token-1", "key-1", "hash-a"};
  REQUIRE(store.submit(a, SubmitLimits{}).outcome == SubmitResult::Outcome::Created);
  NewJob later = a;
  later.id = "00000000000000d5";
  later.idempotency->request_hash = "hash-c";
  CHECK(store.submit(later, SubmitLimits{}).outcome == SubmitResult::Outcome::KeyConflict);
  store.set_key_retention(-1000);
  CHECK(store.submit(later, SubmitLimits{}).outcome == SubmitResult::Outcome::Created);
}
