// The stores the JobStore contract suite runs against. A factory owns one empty store (a file,
// a database) for the duration of a test case; open() gives another handle onto it, as a
// second process (or node) would have.
#pragma once

#include "jobs/sqlite_job_store.h"
#include "temp_dir.h"

#include <memory>

namespace sphdrop::testing {

struct SqliteStore {
  static constexpr const char* kName = "sqlite";
  static constexpr bool kShared = false;  // submit listeners fire in the submitting process only
  TempDir dir{"store"};
  std::unique_ptr<jobs::JobStore> open() {
    return std::make_unique<jobs::SqliteJobStore>(dir.path() / "jobs.db");
  }
};

}  // namespace sphdrop::testing
