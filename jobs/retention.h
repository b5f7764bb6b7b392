// Retention (--retention-days N): finished jobs older than N days are removed with their
// files (a tombstone answers 410 for them for N days more, then they are unknown: 404). Runs
// once at start and then every `every_ms` on its own thread.
#pragma once

#include "jobs/job_service.h"

#include <condition_variable>
#include <mutex>
#include <thread>

namespace sphdrop::jobs {

class Retention {
 public:
  Retention(JobService& service, double days, Millis every_ms = 3'600'000);
  ~Retention();
  Retention(const Retention&) = delete;
  Retention& operator=(const Retention&) = delete;

  /// One pass: purges what finished before now - days; returns how many jobs it removed.
  int run_once();

 private:
  void loop();

  JobService& service_;
  Millis keep_ms_;
  Millis every_ms_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace sphdrop::jobs
