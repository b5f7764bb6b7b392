#include "jobs/retention.h"

#include "jobs/log.h"

namespace sphdrop::jobs {

Retention::Retention(JobService& service, double days, Millis every_ms)
    : service_(service),
      keep_ms_(static_cast<Millis>(days * 86'400'000.0)),
      task_("retention", every_ms, [this] { run_once(); }) {}

int Retention::run_once() {
  const Millis now = now_ms();
  const int removed = service_.purge_finished(now - keep_ms_);
  const int forgotten = service_.forget_tombstones(now - keep_ms_);
  if (removed > 0 || forgotten > 0)
    log_line("retention", std::to_string(removed) + " finished job(s) removed, " +
                              std::to_string(forgotten) + " tombstone(s) dropped");
  return removed;
}

}  // namespace sphdrop::jobs
