// What the node roles share (`sphdrop serve`, API and workers; `sphdrop worker`, workers only):
// the job store named by --store, and the node's name in worker names and logs.
#pragma once

#include "jobs/job_store.h"

#include <filesystem>
#include <memory>
#include <string>

namespace sphdrop::cli {

struct OpenedStore {
  std::unique_ptr<jobs::JobStore> store;
  /// Several processes (nodes) use it at once: no data-directory lock, no start-up re-queue
  /// of running jobs (their workers may be alive elsewhere); the lease reaper recovers them.
  bool shared = false;
};

/// Opens the store that `spec` names: empty (then $SPHDROP_STORE, else SQLite DATA/jobs.db),
/// "sqlite:PATH", or a PostgreSQL URI "postgresql://user@host:port/db?...". A PostgreSQL
/// server that does not answer yet is waited for up to `wait_seconds`, with back-off.
/// Throws std::runtime_error (bad spec) or jobs::StoreError.
OpenedStore open_store(std::string spec, const std::filesystem::path& data, int pool_size,
                       double wait_seconds);

/// The value of a node option that takes a whole number in [lo, hi]; throws
/// std::runtime_error naming the option ("--workers must be an integer in [0, 256]").
long long to_integer(const std::string& option, const std::string& value, long long lo, long long hi);

/// host:pid:boot-time, unique per process; prefixes worker names.
std::string node_name();

}  // namespace sphdrop::cli
