// A PostgreSQL connection for PgJobStore over libpq's asynchronous API: every statement runs
// under a client-side deadline (poll on the socket), so a stopped, unreachable or stalled
// server turns into a StoreError within the deadline instead of a hung thread. Parameters are
// sent as text; results are read as text.
#pragma once

#include "jobs/job_store.h"

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

struct pg_conn;
struct pg_result;

namespace sphdrop::jobs::pg {

/// Positional parameters ($1, $2, ...) as text; nullopt is SQL NULL.
class Params {
 public:
  Params& add(const std::string& v) { return push(v); }
  Params& add(const char* v) { return push(std::string(v)); }
  Params& add(std::int64_t v) { return push(std::to_string(v)); }
  Params& add(int v) { return push(std::to_string(v)); }
  Params& add(double v);
  Params& add(bool v) { return push(v ? "true" : "false"); }
  Params& null() {
    values_.emplace_back(std::nullopt);
    return *this;
  }
  template <class T>
  Params& add(const std::optional<T>& v) {
    return v ? add(*v) : null();
  }
  /// A text[] literal ({"a","b"}) of the given strings.
  Params& add_array(const std::vector<std::string>& items);
  /// The placeholder of the next parameter ("$3"), then adds it: for SQL built piece by piece.
  template <class T>
  std::string next(const T& v) {
    add(v);
    return "$" + std::to_string(values_.size());
  }

  size_t size() const { return values_.size(); }
  const std::vector<std::optional<std::string>>& values() const { return values_; }

 private:
  Params& push(std::string v) {
    values_.emplace_back(std::move(v));
    return *this;
  }
  std::vector<std::optional<std::string>> values_;
};

/// One result set (rows of text); owns the PGresult.
class Result {
 public:
  explicit Result(pg_result* r = nullptr) : r_(r) {}
  ~Result();
  Result(Result&& o) noexcept : r_(o.r_) { o.r_ = nullptr; }
  Result& operator=(Result&& o) noexcept;
  Result(const Result&) = delete;
  Result& operator=(const Result&) = delete;

  int rows() const;
  long affected() const;  // rows changed by INSERT/UPDATE/DELETE
  bool is_null(int row, int col) const;
  std::string text(int row, int col) const;
  std::optional<std::string> opt_text(int row, int col) const;
  std::int64_t i64(int row, int col) const;
  std::optional<std::int64_t> opt_i64(int row, int col) const;
  double real(int row, int col) const;
  bool boolean(int row, int col) const;

 private:
  pg_result* r_;
};

/// The SQLSTATE class of a failure: a lost connection, a conflict worth retrying the
/// transaction for (serialization failure, deadlock), or anything else.
enum class Failure { Connection, Retryable, Other };

class PgError : public StoreError {
 public:
  PgError(const std::string& what, Failure failure, std::string sqlstate = {})
      : StoreError(what), failure_(failure), sqlstate_(std::move(sqlstate)) {}
  Failure failure() const { return failure_; }
  const std::string& sqlstate() const { return sqlstate_; }

 private:
  Failure failure_;
  std::string sqlstate_;
};

class Connection {
 public:
  /// Connects (blocking at most `connect_timeout_s`, libpq's connect_timeout). `conninfo` is a
  /// libpq URI or key=value string; its settings win over the defaults set here. Throws PgError.
  Connection(const std::string& conninfo, std::chrono::milliseconds statement_timeout,
             const std::string& application_name);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  /// Runs one statement; throws PgError (Connection when the link broke, which also marks this
  /// connection bad).
  Result exec(const std::string& sql, const Params& params = {});
  /// True while usable: not marked bad, and the server has not closed or terminated it (an
  /// idle connection is checked without blocking, so a restarted server is noticed before a
  /// statement is sent).
  bool healthy();
  /// The socket, for waiting on notifications; PQconsumeInput + notifications below.
  int socket() const;
  /// Reads what arrived; returns the channels of the notifications received. Throws PgError.
  std::vector<std::string> take_notifications();

 private:
  void wait_socket(bool for_write, std::chrono::steady_clock::time_point deadline);
  [[noreturn]] void broken(const std::string& what);

  pg_conn* conn_ = nullptr;
  std::chrono::milliseconds timeout_;
  bool bad_ = false;
};

/// "postgresql://user@host:5432/db?sslmode=require" without the password, for logs.
std::string redact(const std::string& conninfo);
/// True when `spec` names a PostgreSQL database (postgresql:// or postgres:// URI).
bool is_postgres_uri(const std::string& spec);

}  // namespace sphdrop::jobs::pg
