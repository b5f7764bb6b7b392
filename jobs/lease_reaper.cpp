#include "jobs/lease_reaper.h"

#include "jobs/log.h"

namespace sphdrop::jobs {

LeaseReaper::LeaseReaper(JobStore& store, Millis every_ms)
    : task_("reaper", every_ms, [&store] {
        if (int n = store.requeue_expired())
          log_line("reaper", std::to_string(n) + " job(s) with expired leases re-queued");
      }) {}

}  // namespace sphdrop::jobs
