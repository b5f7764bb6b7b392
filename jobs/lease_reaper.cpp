#include "jobs/lease_reaper.h"

#include "jobs/log.h"

#include <chrono>

namespace sphdrop::jobs {

LeaseReaper::LeaseReaper(JobStore& store, Millis every_ms)
    : store_(store), every_ms_(every_ms), thread_([this] { loop(); }) {}

LeaseReaper::~LeaseReaper() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void LeaseReaper::loop() {
  bool failing = false;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    lock.unlock();
    try {
      if (int n = store_.requeue_expired())
        log_line("reaper", std::to_string(n) + " job(s) with expired leases re-queued");
      failing = false;
    } catch (const std::exception& e) {
      if (!failing) log_line("reaper", std::string("cannot reach the job store: ") + e.what());
      failing = true;
    }
    lock.lock();
    cv_.wait_for(lock, std::chrono::milliseconds(every_ms_), [&] { return stopping_; });
  }
}

}  // namespace sphdrop::jobs
