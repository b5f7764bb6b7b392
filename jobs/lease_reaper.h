// The lease reaper of a node without workers (an API-only node): every `every_ms` it re-queues
// the running jobs whose lease has ended (their worker died), so that fail-over does not wait
// for a worker node to do it. Every node runs one (a WorkerPool reaps from its first thread);
// requeue_expired() is safe to run from many nodes at once.
#pragma once

#include "jobs/job_store.h"
#include "jobs/periodic_task.h"

namespace sphdrop::jobs {

class LeaseReaper {
 public:
  LeaseReaper(JobStore& store, Millis every_ms);

 private:
  PeriodicTask task_;
};

}  // namespace sphdrop::jobs
