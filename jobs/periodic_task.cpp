#include "jobs/periodic_task.h"

#include "jobs/log.h"

#include <chrono>
#include <exception>

namespace sphdrop::jobs {

PeriodicTask::PeriodicTask(std::string name, Millis every_ms, std::function<void()> pass)
    : name_(std::move(name)), every_ms_(every_ms), pass_(std::move(pass)), thread_([this] { loop(); }) {}

PeriodicTask::~PeriodicTask() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void PeriodicTask::loop() {
  bool failing = false;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    lock.unlock();
    try {
      pass_();
      failing = false;
    } catch (const std::exception& e) {
      if (!failing) log_line(name_, std::string("pass failed, retried every period: ") + e.what());
      failing = true;
    }
    lock.lock();
    cv_.wait_for(lock, std::chrono::milliseconds(every_ms_), [this] { return stopping_; });
  }
}

}  // namespace sphdrop::jobs
