// The worker pool: `workers` threads (never HTTP threads) that claim jobs from the JobStore and
// run each with run_simulation in its artifact directory. While a job runs (in every phase, the
// deformation included) its worker renews the lease, stores progress and checks the job's disk
// quota every `heartbeat_ms`, and stops the run (should_stop, polled every step) on cancel, on
// the wall-time limit, on the disk quota, on shutdown, or when the lease was lost. Each job's
// own log (job_log.h) gets its attempts, progress and end. When the store cannot record how a
// job ended because the disk is full, the worker releases the disk reserve and tries again.
//
// When the store cannot be reached the run goes on and the lease is renewed once it answers
// again. A lease that could not be renewed for 3/4 of its length stops the run at a checkpoint
// (the lease is still ours, so the checkpoint is safe to write) and leaves the job to the
// reaper; a lease found lost, or not renewed for its whole length, aborts the run without
// writing anything more, since another worker may already hold the job and its directory.
#pragma once

#include "core/run/run_driver.h"
#include "jobs/artifacts.h"
#include "jobs/disk_reserve.h"
#include "jobs/job_store.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace sphdrop::jobs {

/// Runs one simulation; the service uses run_simulation (default_runner()), tests may inject.
using Runner = std::function<RunResult(const RunConfig&, const std::filesystem::path&,
                                       const RunHooks&)>;
/// sphdrop::run_simulation (defined in real_runner.cpp).
Runner default_runner();
/// Makes the frame sink of one job; may return null (no frames).
using FrameSinkFactory = std::function<std::unique_ptr<FrameSink>(const RunConfig&)>;

struct WorkerOptions {
  int workers = 1;
  int threads_per_job = 1;        // RunHooks::threads
  double max_wall_seconds = 0;    // per job, summed over attempts; 0 = unlimited
  Millis lease_ms = 60'000;       // a worker silent this long is presumed dead
  Millis heartbeat_ms = 500;      // progress to the store, cancel check
  Millis idle_poll_ms = 1000;     // claim attempts when nothing woke the pool
  Millis reap_every_ms = 10'000;  // requeue_expired
  std::string node = "local";     // prefix of worker names (host:pid:boot)
  std::vector<std::string> processes = {"sph-drop"};  // the process ids these workers run
  long max_jobs = 0;              // claims in all; then the threads end (batch pilots). 0: no end
  std::uintmax_t max_job_bytes = 0;  // disk quota of one job's folder; 0 = unlimited
  DiskReserve* reserve = nullptr;    // released to record a job's end on a full disk; may be null
  Millis log_progress_every_ms = 10'000;  // progress lines in the job's log
};

class WorkerPool {
 public:
  WorkerPool(JobStore& store, const ArtifactStore& artifacts, Runner runner,
             FrameSinkFactory frames, WorkerOptions options);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void start();
  /// A job was submitted: an idle worker claims it now instead of at its next poll.
  void wake();
  /// Fast path for DELETE: the local worker running `id` stops at its next step.
  void cancel(const std::string& id);
  /// Stops claiming, stops the running jobs at their next step and gives them back to the
  /// queue (accepted, resumable from their checkpoint), then joins the threads. Idempotent.
  void shutdown();

  int configured() const { return options_.workers; }
  int alive() const { return alive_.load(); }  // threads inside their loop
  int busy() const { return busy_.load(); }    // threads running a job
  /// True once max_jobs claims were made and every thread has ended.
  bool exhausted() const { return options_.max_jobs > 0 && started_ && alive_.load() == 0; }
  const WorkerOptions& options() const { return options_; }

 private:
  void loop(int index);
  /// `claimed_at`: when the claim was sent, a lower bound of the lease's start.
  void run_job(const std::string& worker, const JobRecord& job,
               std::chrono::steady_clock::time_point claimed_at);
  bool reserve_claim();  // max_jobs: false when no claim is left

  JobStore& store_;
  const ArtifactStore& artifacts_;
  Runner runner_;
  FrameSinkFactory frames_;
  WorkerOptions options_;

  std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::uint64_t wakeups_ = 0;
  std::atomic<bool> stop_runs_{false};
  std::map<std::string, std::shared_ptr<std::atomic<bool>>> active_;  // job id -> cancel flag
  std::vector<std::thread> threads_;
  std::atomic<int> alive_{0}, busy_{0};
  std::atomic<long> claims_{0};  // claims made or being made (max_jobs)
  std::atomic<bool> started_{false};
};

}  // namespace sphdrop::jobs
