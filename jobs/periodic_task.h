// A background thread that runs one task at start and then every `every_ms` until it is
// destroyed (the lease reaper, retention). A failing pass is logged once per run of failures
// under the task's name and retried at the next period; it never ends the thread.
#pragma once

#include "jobs/job.h"

#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace sphdrop::jobs {

class PeriodicTask {
 public:
  PeriodicTask(std::string name, Millis every_ms, std::function<void()> pass);
  ~PeriodicTask();  // stops and joins
  PeriodicTask(const PeriodicTask&) = delete;
  PeriodicTask& operator=(const PeriodicTask&) = delete;

 private:
  void loop();

  std::string name_;
  Millis every_ms_;
  std::function<void()> pass_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::thread thread_;  // last: starts once the members above exist
};

}  // namespace sphdrop::jobs
