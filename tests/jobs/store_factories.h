// The stores the JobStore contract suite runs against. A factory owns one empty store (a file,
// a database) for the duration of a test case; open() gives another handle onto it, as a
// second process (or node) would have.
#pragma once

#include "jobs/pg_connection.h"
#include "jobs/pg_job_store.h"
#include "jobs/sqlite_job_store.h"
#include "temp_dir.h"

#include <cstdlib>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>

namespace sphdrop::testing {

struct SqliteStore {
  static constexpr const char* kName = "sqlite";
  static constexpr bool kShared = false;  // submit listeners fire in the submitting process only
  TempDir dir{"store"};
  std::unique_ptr<jobs::JobStore> open() {
    return std::make_unique<jobs::SqliteJobStore>(dir.path() / "jobs.db");
  }
};

/// A fresh database on the PostgreSQL server that the CTest fixture started
/// (tests/jobs/pg_cluster.sh); SPHDROP_TEST_PG holds the libpq connection string of its
/// maintenance database. The database is dropped afterwards.
struct PgStore {
  static constexpr const char* kName = "postgresql";
  static constexpr bool kShared = true;  // NOTIFY reaches every node

  PgStore() : server_(server_conninfo()) {
    std::random_device rd;
    char name[32];
    std::snprintf(name, sizeof name, "contract_%08x%08x", rd(), rd());
    database_ = name;
    admin("CREATE DATABASE " + database_);
  }
  ~PgStore() {
    try {
      admin("DROP DATABASE IF EXISTS " + database_ + " WITH (FORCE)");
    } catch (const std::exception&) {
    }
  }
  PgStore(const PgStore&) = delete;
  PgStore& operator=(const PgStore&) = delete;

  /// libpq keeps the last of repeated keywords: the test database replaces the server's.
  std::string conninfo() const { return server_ + " dbname=" + database_; }
  std::unique_ptr<jobs::JobStore> open() { return std::make_unique<jobs::PgJobStore>(conninfo()); }

  static std::string server_conninfo() {
    const char* c = std::getenv("SPHDROP_TEST_PG");
    if (!c || !*c)
      throw std::runtime_error(
          "SPHDROP_TEST_PG is not set: run the PostgreSQL cases through ctest, whose fixture "
          "starts a server (tests/jobs/pg_cluster.sh), or set it to a libpq connection string");
    return c;
  }

 private:
  void admin(const std::string& sql) {
    jobs::pg::Connection c(server_, std::chrono::seconds(30), "sphdrop-test");
    c.exec(sql);
  }
  std::string server_, database_;
};

}  // namespace sphdrop::testing
