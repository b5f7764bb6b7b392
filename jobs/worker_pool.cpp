#include "jobs/worker_pool.h"

#include "jobs/log.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <sstream>

namespace sphdrop::jobs {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

enum class StopReason { None, Cancel, Shutdown, Timeout, LeaseLost };

/// What the worker knows of its run between heartbeats.
struct Tracker {
  std::mutex mutex;
  bool have = false;
  Progress latest;
  double dt = 0;
  // EWMA of simulation steps per wall second, for eta_seconds (an estimate).
  double rate = 0;
  long rate_step = -1;
  double rate_wall = 0;

  json sim_json() const {
    json j = {{"step", latest.step},
              {"total_steps", latest.total_steps},
              {"time", latest.time},
              {"t_end", latest.t_end},
              {"dt", dt},
              {"particles", latest.particles},
              {"energy_rel_drift", latest.energy_rel_drift},
              {"steps_per_second", rate > 0 ? rate : latest.steps_per_second}};
    if (latest.energies.is_object()) j.update(latest.energies);  // the energy.csv names
    return j;
  }
  int percent() const {
    double f = latest.t_end > 0 ? latest.time / latest.t_end
               : latest.total_steps > 0
                   ? static_cast<double>(latest.step) / static_cast<double>(latest.total_steps)
                   : 0.0;
    if (!std::isfinite(f)) f = 0;
    return static_cast<int>(std::floor(100.0 * std::clamp(f, 0.0, 0.99)));
  }
  void update_rate() {
    if (rate_step >= 0 && latest.step > rate_step && latest.wall_seconds > rate_wall) {
      const double inst = static_cast<double>(latest.step - rate_step) /
                          (latest.wall_seconds - rate_wall);
      rate = rate > 0 ? 0.7 * rate + 0.3 * inst : inst;
    }
    if (rate_step < 0 || latest.step > rate_step) {
      rate_step = latest.step;
      rate_wall = latest.wall_seconds;
    }
    if (rate <= 0 && latest.steps_per_second > 0) rate = latest.steps_per_second;
  }
  std::optional<double> eta() const {
    if (rate <= 0 || latest.total_steps <= 0) return std::nullopt;
    return std::max(0.0, static_cast<double>(latest.total_steps - latest.step) / rate);
  }
};

}  // namespace

WorkerPool::WorkerPool(JobStore& store, const ArtifactStore& artifacts, Runner runner,
                       FrameSinkFactory frames, WorkerOptions options)
    : store_(store),
      artifacts_(artifacts),
      runner_(std::move(runner)),
      frames_(std::move(frames)),
      options_(std::move(options)) {
  if (options_.workers < 1) options_.workers = 1;
}

WorkerPool::~WorkerPool() { shutdown(); }

void WorkerPool::start() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!threads_.empty() || stopping_) return;
  for (int i = 0; i < options_.workers; ++i) {
    alive_.fetch_add(1);  // counted before the thread runs, so /health never flickers at start
    threads_.emplace_back([this, i] { loop(i); });
  }
}

void WorkerPool::wake() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++wakeups_;
  }
  cv_.notify_all();
}

void WorkerPool::cancel(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = active_.find(id);
  if (it != active_.end()) it->second->store(true);
}

void WorkerPool::shutdown() {
  std::vector<std::thread> threads;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    stop_runs_.store(true);
    threads.swap(threads_);
  }
  cv_.notify_all();
  for (auto& t : threads) t.join();
}

void WorkerPool::loop(int index) {
  const std::string worker = options_.node + "/w" + std::to_string(index);
  auto last_reap = Clock::now() - std::chrono::milliseconds(options_.reap_every_ms);
  try {
    for (;;) {
      std::uint64_t seen;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (stopping_) break;
        seen = wakeups_;
      }
      if (index == 0 && seconds_since(last_reap) * 1000 >= static_cast<double>(options_.reap_every_ms)) {
        last_reap = Clock::now();
        try {
          if (int n = store_.requeue_expired())
            log_line("worker", std::to_string(n) + " job(s) with expired leases re-queued");
        } catch (const std::exception& e) {
          log_line("worker", std::string("lease reaper: ") + e.what());
        }
      }
      std::optional<JobRecord> job;
      try {
        job = store_.claim(ClaimRequest{worker, options_.lease_ms, options_.processes});
      } catch (const std::exception& e) {
        log_line("worker", worker + " cannot claim: " + e.what());
      }
      if (job) {
        busy_.fetch_add(1);
        run_job(worker, *job);
        busy_.fetch_sub(1);
        continue;
      }
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(options_.idle_poll_ms),
                   [&] { return stopping_ || wakeups_ != seen; });
    }
  } catch (const std::exception& e) {
    log_line("worker", worker + " died: " + e.what());
  }
  alive_.fetch_sub(1);
}

void WorkerPool::run_job(const std::string& worker, const JobRecord& job) {
  const std::string& id = job.id;
  const Lease lease = lease_of(job);
  const bool resume = job.attempts > 1;
  log_line("job", id + " running attempt=" + std::to_string(job.attempts) + " worker=" + worker +
                      (resume ? " (resuming from checkpoint)" : ""));
  auto cancel_flag = std::make_shared<std::atomic<bool>>(job.cancel_requested);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    active_[id] = cancel_flag;
  }
  const auto t0 = Clock::now();
  const double prior_wall = job.wall_seconds;
  auto total_wall = [&] { return prior_wall + seconds_since(t0); };

  auto finish = [&](Outcome o, const std::string& what) {
    o.wall_seconds = total_wall();
    try {
      if (store_.finish(lease, o))
        log_line("job", id + " " + to_string(o.status) + " " + what);
      else
        log_line("job", id + " finished by " + worker + " after its lease was lost: " + what);
    } catch (const std::exception& e) {
      log_line("job", id + " cannot record the end of the run (" + what + "): " + e.what());
    }
  };

  Tracker tracker;
  StopReason reason = StopReason::None;
  RunResult result;
  try {
    const RunConfig config = RunConfig::from_json(job.config);
    tracker.dt = config.physics.dt;
    std::unique_ptr<FrameSink> sink = frames_ ? frames_(config) : nullptr;

    auto last_beat = Clock::now() - std::chrono::milliseconds(options_.heartbeat_ms);
    RunHooks hooks;
    hooks.on_progress = [&](const Progress& p) {
      std::lock_guard<std::mutex> lock(tracker.mutex);
      tracker.latest = p;
      tracker.have = true;
    };
    hooks.should_stop = [&]() -> bool {
      if (reason != StopReason::None) return true;
      if (stop_runs_.load()) reason = StopReason::Shutdown;
      if (cancel_flag->load()) reason = StopReason::Cancel;
      if (options_.max_wall_seconds > 0 && total_wall() > options_.max_wall_seconds)
        reason = StopReason::Timeout;
      if (reason == StopReason::None &&
          seconds_since(last_beat) * 1000 >= static_cast<double>(options_.heartbeat_ms)) {
        last_beat = Clock::now();
        ProgressUpdate u;
        {
          std::lock_guard<std::mutex> lock(tracker.mutex);
          if (tracker.have) {
            tracker.update_rate();
            u.progress = tracker.percent();
            u.message = "step " + std::to_string(tracker.latest.step) + " of " +
                        std::to_string(tracker.latest.total_steps);
            u.sim = tracker.sim_json();
            u.eta_seconds = tracker.eta();
          } else {
            u.progress = job.progress;
            u.message = resume ? "resuming from checkpoint" : "starting";
          }
        }
        u.wall_seconds = total_wall();
        try {
          const LeaseState state = store_.heartbeat(lease, options_.lease_ms, u);
          if (!state.held) reason = StopReason::LeaseLost;
          else if (state.cancel_requested) reason = StopReason::Cancel;
        } catch (const std::exception& e) {
          log_line("job", id + " heartbeat failed: " + e.what());  // keep running; retry
        }
      }
      return reason != StopReason::None;
    };
    hooks.frames = sink.get();
    hooks.threads = options_.threads_per_job;
    hooks.resume = resume;
    result = runner_(config, artifacts_.job_dir(id), hooks);
  } catch (const config::ConfigError& e) {
    result.status = RunStatus::Failed;
    result.failure_kind = FailureKind::Input;
    result.message = e.what();
  } catch (const std::exception& e) {
    result.status = RunStatus::Failed;
    result.failure_kind = FailureKind::Internal;
    result.message = std::string("unexpected error: ") + e.what();
  } catch (...) {
    result.status = RunStatus::Failed;
    result.failure_kind = FailureKind::Internal;
    result.message = "unexpected error";
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    active_.erase(id);
  }

  Outcome o;
  {
    std::lock_guard<std::mutex> lock(tracker.mutex);
    if (tracker.have) o.sim = tracker.sim_json();
  }
  std::ostringstream summary;
  summary << "steps=" << result.steps_done << " t=" << result.time << " wall="
          << result.wall_seconds << "s";
  switch (result.status) {
    case RunStatus::Completed:
      o.status = JobStatus::Successful;
      o.progress = 100;
      o.message = result.message.empty() ? "completed" : result.message;
      finish(o, summary.str());
      return;
    case RunStatus::Failed:
      o.status = JobStatus::Failed;
      o.failure_kind = to_string(result.failure_kind);
      o.failure_reason = result.message;
      o.message = "failed: " + result.message;
      finish(o, "kind=" + *o.failure_kind + " reason=" + result.message);
      return;
    case RunStatus::Stopped: break;
  }
  switch (reason) {
    case StopReason::Cancel:
      o.status = JobStatus::Dismissed;
      o.message = "dismissed: cancelled by the client at step " + std::to_string(result.steps_done);
      finish(o, summary.str());
      return;
    case StopReason::Timeout: {
      std::ostringstream why;
      why << "wall-time limit of " << options_.max_wall_seconds << " s exceeded at step "
          << result.steps_done;
      o.status = JobStatus::Failed;
      o.failure_kind = "timeout";
      o.failure_reason = why.str();
      o.message = "failed: " + why.str();
      finish(o, "kind=timeout " + summary.str());
      return;
    }
    case StopReason::Shutdown:
      try {
        if (store_.release(lease, "interrupted by server shutdown; resumes from its last "
                                       "checkpoint", total_wall()))
          log_line("job", id + " accepted (released at shutdown, resumable) " + summary.str());
      } catch (const std::exception& e) {
        log_line("job", id + " cannot release at shutdown: " + e.what());
      }
      return;
    case StopReason::LeaseLost:
      log_line("job", id + " stopped: lease lost (re-queued elsewhere) " + summary.str());
      return;
    case StopReason::None:
      o.status = JobStatus::Failed;
      o.failure_kind = "internal";
      o.failure_reason = "the run stopped without being asked to";
      o.message = "failed: " + *o.failure_reason;
      finish(o, "kind=internal " + summary.str());
      return;
  }
}

}  // namespace sphdrop::jobs
