// Retention (--retention-days N): finished jobs older than N days are removed with their
// files (a tombstone answers 410 for them for N days more, then they are unknown: 404). Runs
// once at start and then every `every_ms` on its own thread.
#pragma once

#include "jobs/job_service.h"
#include "jobs/periodic_task.h"

namespace sphdrop::jobs {

class Retention {
 public:
  Retention(JobService& service, double days, Millis every_ms = 3'600'000);

  /// One pass: purges what finished before now - days; returns how many jobs it removed.
  int run_once();

 private:
  JobService& service_;
  Millis keep_ms_;
  PeriodicTask task_;  // last: its first pass runs at once and uses the members above
};

}  // namespace sphdrop::jobs
