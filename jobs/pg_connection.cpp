#include "jobs/pg_connection.h"

#include <libpq-fe.h>
#include <poll.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace sphdrop::jobs::pg {

namespace {

using Clock = std::chrono::steady_clock;

void ignore_notice(void*, const char*) {}

Failure classify(const std::string& sqlstate) {
  if (sqlstate.rfind("08", 0) == 0) return Failure::Connection;  // connection exception
  if (sqlstate == "57P01" || sqlstate == "57P02" || sqlstate == "57P03")
    return Failure::Connection;  // admin shutdown, crash shutdown, cannot connect now
  if (sqlstate == "40001" || sqlstate == "40P01") return Failure::Retryable;
  return Failure::Other;
}

std::string first_line(const char* msg) {
  std::string s = msg ? msg : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

}  // namespace

// --- Params, Result ------------------------------------------------------------------------

Params& Params::add(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return push(buf);
}

Params& Params::add_array(const std::vector<std::string>& items) {
  std::string lit = "{";
  for (size_t i = 0; i < items.size(); ++i) {
    if (i) lit += ',';
    lit += '"';
    for (char c : items[i]) {
      if (c == '"' || c == '\\') lit += '\\';
      lit += c;
    }
    lit += '"';
  }
  return push(lit + "}");
}

Result::~Result() { PQclear(r_); }

Result& Result::operator=(Result&& o) noexcept {
  if (this != &o) {
    PQclear(r_);
    r_ = o.r_;
    o.r_ = nullptr;
  }
  return *this;
}

int Result::rows() const { return r_ ? PQntuples(r_) : 0; }
long Result::affected() const {
  const char* n = r_ ? PQcmdTuples(r_) : "";
  return n && *n ? std::strtol(n, nullptr, 10) : 0;
}
bool Result::is_null(int row, int col) const { return PQgetisnull(r_, row, col) != 0; }
std::string Result::text(int row, int col) const {
  return std::string(PQgetvalue(r_, row, col), static_cast<size_t>(PQgetlength(r_, row, col)));
}
std::optional<std::string> Result::opt_text(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return text(row, col);
}
std::int64_t Result::i64(int row, int col) const {
  return std::strtoll(PQgetvalue(r_, row, col), nullptr, 10);
}
std::optional<std::int64_t> Result::opt_i64(int row, int col) const {
  if (is_null(row, col)) return std::nullopt;
  return i64(row, col);
}
double Result::real(int row, int col) const { return std::strtod(PQgetvalue(r_, row, col), nullptr); }
bool Result::boolean(int row, int col) const { return PQgetvalue(r_, row, col)[0] == 't'; }

// --- Connection ----------------------------------------------------------------------------

Connection::Connection(const std::string& conninfo, std::chrono::milliseconds statement_timeout,
                       const std::string& application_name)
    : timeout_(statement_timeout) {
  // Defaults first: the caller's connection string (expanded from "dbname") overrides them.
  const char* keys[] = {"connect_timeout", "application_name", "keepalives_idle",
                        "keepalives_interval", "keepalives_count", "dbname", nullptr};
  const char* values[] = {"5", application_name.c_str(), "10", "5", "3", conninfo.c_str(), nullptr};
  conn_ = PQconnectdbParams(keys, values, /*expand_dbname=*/1);
  if (!conn_ || PQstatus(conn_) != CONNECTION_OK) {
    const std::string msg = conn_ ? first_line(PQerrorMessage(conn_)) : "out of memory";
    PQfinish(conn_);
    conn_ = nullptr;
    throw PgError("cannot connect to PostgreSQL: " + msg, Failure::Connection);
  }
  PQsetNoticeProcessor(conn_, ignore_notice, nullptr);
  if (PQsetnonblocking(conn_, 1) != 0) {
    PQfinish(conn_);
    conn_ = nullptr;
    throw PgError("cannot make the PostgreSQL connection non-blocking", Failure::Connection);
  }
  const std::string ms = std::to_string(timeout_.count());
  exec("SET statement_timeout = " + ms + "; SET lock_timeout = " + ms +
       "; SET idle_in_transaction_session_timeout = 60000; SET TIME ZONE 'UTC'");
}

Connection::~Connection() { PQfinish(conn_); }

void Connection::broken(const std::string& what) {
  bad_ = true;
  throw PgError("PostgreSQL connection lost: " + what, Failure::Connection);
}

void Connection::wait_socket(bool for_write, Clock::time_point deadline) {
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0)
      broken("no answer within " + std::to_string(timeout_.count() / 1000.0) + " s");
    pollfd p{PQsocket(conn_), static_cast<short>(for_write ? (POLLOUT | POLLIN) : POLLIN), 0};
    const int n = ::poll(&p, 1, static_cast<int>(left.count()));
    if (n > 0) return;
    if (n < 0 && errno != EINTR) broken(std::strerror(errno));
  }
}

Result Connection::exec(const std::string& sql, const Params& params) {
  if (bad_ || !conn_) throw PgError("PostgreSQL connection lost", Failure::Connection);
  // The server's statement_timeout answers first; this deadline catches a silent server.
  const auto deadline = Clock::now() + timeout_ + std::chrono::seconds(2);
  std::vector<const char*> values;
  values.reserve(params.size());
  for (const auto& v : params.values()) values.push_back(v ? v->c_str() : nullptr);
  // Without parameters: the simple protocol, which also runs several statements at once.
  const int sent = values.empty()
                       ? PQsendQuery(conn_, sql.c_str())
                       : PQsendQueryParams(conn_, sql.c_str(), static_cast<int>(values.size()),
                                           nullptr, values.data(), nullptr, nullptr, 0);
  if (!sent) broken(first_line(PQerrorMessage(conn_)));
  for (;;) {
    const int f = PQflush(conn_);
    if (f == 0) break;
    if (f < 0) broken(first_line(PQerrorMessage(conn_)));
    wait_socket(true, deadline);
    if (!PQconsumeInput(conn_)) broken(first_line(PQerrorMessage(conn_)));
  }
  Result last;
  std::string error, sqlstate;
  for (;;) {
    while (PQisBusy(conn_)) {
      wait_socket(false, deadline);
      if (!PQconsumeInput(conn_)) broken(first_line(PQerrorMessage(conn_)));
    }
    PGresult* r = PQgetResult(conn_);
    if (!r) break;
    const auto st = PQresultStatus(r);
    if (st == PGRES_FATAL_ERROR || st == PGRES_BAD_RESPONSE || st == PGRES_NONFATAL_ERROR) {
      if (error.empty()) {
        error = first_line(PQresultErrorMessage(r));
        const char* code = PQresultErrorField(r, PG_DIAG_SQLSTATE);
        sqlstate = code ? code : "";
      }
      PQclear(r);
    } else {
      last = Result(r);
    }
  }
  if (PQstatus(conn_) != CONNECTION_OK) broken(error.empty() ? "closed by the server" : error);
  if (!error.empty()) {
    const Failure f = classify(sqlstate);
    if (f == Failure::Connection) bad_ = true;
    throw PgError("PostgreSQL: " + error, f, sqlstate);
  }
  return last;
}

bool Connection::healthy() {
  if (bad_ || !conn_ || PQstatus(conn_) != CONNECTION_OK) return false;
  pollfd p{PQsocket(conn_), POLLIN, 0};
  if (::poll(&p, 1, 0) > 0) {
    // an idle connection has nothing to read unless the server ended it (or a notification)
    if (!PQconsumeInput(conn_) || PQstatus(conn_) != CONNECTION_OK) {
      bad_ = true;
      return false;
    }
  }
  return PQtransactionStatus(conn_) == PQTRANS_IDLE;
}

int Connection::socket() const { return conn_ ? PQsocket(conn_) : -1; }

std::vector<std::string> Connection::take_notifications() {
  if (bad_ || !conn_) throw PgError("PostgreSQL connection lost", Failure::Connection);
  if (!PQconsumeInput(conn_) || PQstatus(conn_) != CONNECTION_OK)
    broken(first_line(PQerrorMessage(conn_)));
  std::vector<std::string> channels;
  while (PGnotify* n = PQnotifies(conn_)) {
    channels.emplace_back(n->relname);
    PQfreemem(n);
  }
  return channels;
}

// --- names ---------------------------------------------------------------------------------

bool is_postgres_uri(const std::string& spec) {
  return spec.rfind("postgresql://", 0) == 0 || spec.rfind("postgres://", 0) == 0;
}

std::string redact(const std::string& conninfo) {
  std::string s = conninfo;
  // URI: scheme://user:password@host/...
  if (const auto scheme = s.find("://"); scheme != std::string::npos) {
    const auto start = scheme + 3;
    const auto end = s.find_first_of("/?", start);
    const auto at = s.rfind('@', end == std::string::npos ? s.size() : end);
    if (at != std::string::npos && at >= start) {
      const auto colon = s.find(':', start);
      if (colon != std::string::npos && colon < at) s.replace(colon + 1, at - colon - 1, "***");
    }
  }
  // password=... as a key=value pair or a URI query parameter
  for (size_t pos = 0; (pos = s.find("password=", pos)) != std::string::npos;) {
    const auto v = pos + 9;
    const auto end = s.find_first_of(" &", v);
    s.replace(v, (end == std::string::npos ? s.size() : end) - v, "***");
    pos = v + 3;
  }
  return s;
}

}  // namespace sphdrop::jobs::pg
