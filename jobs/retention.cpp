#include "jobs/retention.h"

#include "jobs/log.h"

#include <chrono>
#include <exception>

namespace sphdrop::jobs {

Retention::Retention(JobService& service, double days, Millis every_ms)
    : service_(service), keep_ms_(static_cast<Millis>(days * 86'400'000.0)), every_ms_(every_ms) {
  thread_ = std::thread([this] { loop(); });
}

Retention::~Retention() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

int Retention::run_once() {
  const Millis now = now_ms();
  const int removed = service_.purge_finished(now - keep_ms_);
  const int forgotten = service_.forget_tombstones(now - keep_ms_);
  if (removed > 0 || forgotten > 0)
    log_line("retention", std::to_string(removed) + " finished job(s) removed, " +
                              std::to_string(forgotten) + " tombstone(s) dropped");
  return removed;
}

void Retention::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    lock.unlock();
    try {
      run_once();
    } catch (const std::exception& e) {
      log_line("retention", std::string("pass failed, retried later: ") + e.what());
    }
    lock.lock();
    cv_.wait_for(lock, std::chrono::milliseconds(every_ms_), [this] { return stopping_; });
  }
}

}  // namespace sphdrop::jobs
