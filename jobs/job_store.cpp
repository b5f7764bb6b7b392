#include "jobs/job_store.h"

namespace sphdrop::jobs {

long JobCounts::of(JobStatus s) const {
  switch (s) {
    case JobStatus::Accepted: return accepted;
    case JobStatus::Running: return running;
    case JobStatus::Successful: return successful;
    case JobStatus::Failed: return failed;
    case JobStatus::Dismissed: return dismissed;
  }
  return 0;
}

Lease lease_of(const JobRecord& claimed) {
  return Lease{claimed.id, claimed.worker.value_or(std::string()), claimed.attempts};
}

}  // namespace sphdrop::jobs
