#include "jobs/worker_pool.h"

#include "jobs/log.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <sstream>
#include <thread>

namespace sphdrop::jobs {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

enum class StopReason { None, Cancel, Shutdown, Timeout, Unrenewable };

std::string seconds_text(Millis ms) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", static_cast<double>(ms) / 1000.0);
  return buf;
}

/// Thrown from should_stop when the lease is (or may be) someone else's: it is no
/// std::exception, so run_simulation lets it through without writing a checkpoint or run.json.
struct LeaseLost {
  std::string why;
};

/// Repeats a store call that throws (the store is unreachable) with back-off until it answers
/// or `deadline` passes; false when it never answered.
template <class F>
bool until_answered(F&& call, Clock::time_point deadline, const std::string& what) {
  std::chrono::milliseconds pause(100);
  for (;;) {
    try {
      call();
      return true;
    } catch (const std::exception& e) {
      if (Clock::now() + pause >= deadline) {
        log_line("job", what + ": " + e.what());
        return false;
      }
    }
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::milliseconds(2000));
  }
}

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
  started_ = true;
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

bool WorkerPool::reserve_claim() {
  if (options_.max_jobs <= 0) return true;
  if (claims_.fetch_add(1) < options_.max_jobs) return true;
  claims_.fetch_sub(1);
  return false;
}

void WorkerPool::loop(int index) {
  const std::string worker = options_.node + "/w" + std::to_string(index);
  auto last_reap = Clock::now() - std::chrono::milliseconds(options_.reap_every_ms);
  bool store_down = false;  // log the store's outages once, not at every poll
  Millis backoff_ms = 0;
  auto store_failed = [&](const std::string& what, const std::exception& e) {
    if (!store_down) log_line("worker", worker + " " + what + ": " + e.what() + " (retrying)");
    store_down = true;
    backoff_ms = std::min<Millis>(5000, std::max<Millis>(options_.idle_poll_ms, backoff_ms * 2));
  };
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
          store_failed("lease reaper", e);
        }
      }
      if (!reserve_claim()) break;  // max_jobs reached
      std::optional<JobRecord> job;
      const auto claimed_at = Clock::now();
      try {
        job = store_.claim(ClaimRequest{worker, options_.lease_ms, options_.processes});
        if (store_down) log_line("worker", worker + ": the job store answers again");
        store_down = false;
        backoff_ms = 0;
      } catch (const std::exception& e) {
        store_failed("cannot claim", e);
      }
      if (job) {
        busy_.fetch_add(1);
        run_job(worker, *job, claimed_at);
        busy_.fetch_sub(1);
        continue;
      }
      if (options_.max_jobs > 0) claims_.fetch_sub(1);
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(store_down ? backoff_ms : options_.idle_poll_ms),
                   [&] { return stopping_ || (!store_down && wakeups_ != seen); });
    }
  } catch (const std::exception& e) {
    log_line("worker", worker + " died: " + e.what());
  }
  alive_.fetch_sub(1);
}

void WorkerPool::run_job(const std::string& worker, const JobRecord& job,
                         Clock::time_point claimed_at) {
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
  // The lease runs at least lease_ms from the last renewal that the store confirmed (measured
  // from when it was sent). Past 3/4 of it the run stops; past all of it, it may be another's.
  const auto lease_length = std::chrono::milliseconds(options_.lease_ms);
  Clock::time_point renewed_at = claimed_at;
  auto lease_end = [&] { return renewed_at + lease_length; };
  auto fence_time = [&] { return renewed_at + lease_length * 3 / 4; };

  auto finish = [&](Outcome o, const std::string& what) {
    o.wall_seconds = total_wall();
    bool held = false;
    if (!until_answered([&] { held = store_.finish(lease, o); }, lease_end(),
                        id + " cannot record the end of the run (" + what + ")"))
      log_line("job", id + " left for the lease reaper: it resumes from its checkpoint elsewhere");
    else if (held)
      log_line("job", id + " " + to_string(o.status) + " " + what);
    else
      log_line("job", id + " finished by " + worker + " after its lease was lost: " + what);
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
    bool heartbeat_failing = false;
    hooks.should_stop = [&]() -> bool {
      if (Clock::now() > lease_end())
        throw LeaseLost{"not renewed for the lease's whole length"};
      if (reason != StopReason::None) return true;
      if (stop_runs_.load()) reason = StopReason::Shutdown;
      if (cancel_flag->load()) reason = StopReason::Cancel;
      if (options_.max_wall_seconds > 0 && total_wall() > options_.max_wall_seconds)
        reason = StopReason::Timeout;
      if (reason == StopReason::None && Clock::now() > fence_time())
        reason = StopReason::Unrenewable;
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
        const auto sent = Clock::now();
        LeaseState state;
        try {
          state = store_.heartbeat(lease, options_.lease_ms, u);
        } catch (const std::exception& e) {
          if (!heartbeat_failing)
            log_line("job", id + " heartbeat failed, the run goes on (it stops at a checkpoint if "
                                 "the lease stays unrenewed for " +
                                 seconds_text(options_.lease_ms * 3 / 4) + "): " + e.what());
          heartbeat_failing = true;
          return false;
        }
        if (!state.held) throw LeaseLost{"the store says another worker holds it now"};
        if (heartbeat_failing) log_line("job", id + " heartbeat renewed again");
        heartbeat_failing = false;
        renewed_at = sent;
        if (state.cancel_requested) reason = StopReason::Cancel;
      }
      return reason != StopReason::None;
    };
    hooks.frames = sink.get();
    hooks.threads = options_.threads_per_job;
    hooks.resume = resume;
    result = runner_(config, artifacts_.job_dir(id), hooks);
  } catch (const LeaseLost& lost) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      active_.erase(id);
    }
    log_line("job", id + " aborted by " + worker + ", lease lost (" + lost.why +
                        "): nothing more written; it resumes elsewhere from its checkpoint");
    return;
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
      for (const auto& note : result.notes) o.message += "; " + note;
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
    case StopReason::Shutdown: {
      bool held = false;
      const auto deadline = std::min(lease_end(), Clock::now() + std::chrono::seconds(5));
      if (until_answered([&] {
            held = store_.release(lease, "interrupted by server shutdown; resumes from its last "
                                         "checkpoint", total_wall());
          }, deadline, id + " cannot release at shutdown") && held)
        log_line("job", id + " accepted (released at shutdown, resumable) " + summary.str());
      return;
    }
    case StopReason::Unrenewable: {
      bool held = false;
      if (until_answered([&] {
            held = store_.release(lease, "its worker lost the job store; resumes from its last "
                                         "checkpoint", total_wall());
          }, lease_end(), id + " cannot release") && held)
        log_line("job", id + " released: the lease could not be renewed " + summary.str());
      else
        log_line("job", id + " stopped at a checkpoint, lease unrenewable: left for the lease "
                             "reaper " + summary.str());
      return;
    }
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
