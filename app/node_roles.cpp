#include "app/node_roles.h"

#include "jobs/log.h"
#include "jobs/pg_connection.h"
#include "jobs/pg_job_store.h"
#include "jobs/sqlite_job_store.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

namespace sphdrop::cli {

OpenedStore open_store(std::string spec, const std::filesystem::path& data, int pool_size,
                       double wait_seconds) {
  if (spec.empty()) {
    const char* env = std::getenv("SPHDROP_STORE");  // keeps a password out of the process list
    if (env) spec = env;
  }
  OpenedStore out;
  if (spec.empty() || spec.rfind("sqlite:", 0) == 0) {
    const std::filesystem::path file = spec.empty() ? data / "jobs.db" : std::filesystem::path(spec.substr(7));
    if (file.empty()) throw std::runtime_error("--store sqlite:PATH needs a path");
    out.store = std::make_unique<jobs::SqliteJobStore>(file);
    return out;
  }
  if (!jobs::pg::is_postgres_uri(spec))
    throw std::runtime_error("--store must be postgresql://... or sqlite:PATH, not '" +
                             jobs::pg::redact(spec) + "'");
  jobs::PgStoreOptions o;
  o.pool_size = pool_size;
  o.application_name = "sphdrop " + node_name();
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_seconds);
  std::chrono::milliseconds pause(250);
  for (bool logged = false;; logged = true) {
    try {
      out.store = std::make_unique<jobs::PgJobStore>(spec, o);
      out.shared = true;
      return out;
    } catch (const jobs::pg::PgError& e) {
      if (e.failure() != jobs::pg::Failure::Connection ||
          std::chrono::steady_clock::now() + pause > give_up)
        throw;
      if (!logged)
        jobs::log_line("store", std::string(e.what()) + "; waiting up to " +
                                    std::to_string(static_cast<int>(wait_seconds)) + " s");
    }
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::milliseconds(5000));
  }
}

long long to_integer(const std::string& option, const std::string& value, long long lo, long long hi) {
  char* end = nullptr;
  const long long n = std::strtoll(value.c_str(), &end, 10);
  if (value.empty() || *end || n < lo || n > hi)
    throw std::runtime_error(option + " must be an integer in [" + std::to_string(lo) + ", " +
                             std::to_string(hi) + "]");
  return n;
}

std::string node_name() {
  char host[256] = "localhost";
  ::gethostname(host, sizeof host - 1);
  static const long boot = static_cast<long>(jobs::now_ms() % 100000000);
  return std::string(host) + ":" + std::to_string(::getpid()) + ":" + std::to_string(boot);
}

}  // namespace sphdrop::cli
