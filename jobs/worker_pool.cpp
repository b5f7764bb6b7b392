#include "jobs/worker_pool.h"

#include "jobs/job_log.h"
#include "jobs/log.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <sstream>
#include <thread>

namespace sphdrop::jobs {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

enum class StopReason { None, Cancel, Shutdown, Timeout, DiskQuota, Unrenewable };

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
  json energies;  // of the latest report that had them (diagnostic steps)
  double dt = 0;
  // EWMA of steps (of any phase) per wall second, for eta_seconds (an estimate).
  double rate = 0;
  long rate_work = -1;
  double rate_wall = 0;

  void take(const Progress& p) {
    latest = p;  // no allocation: only diagnostic steps' reports carry energies
    if (!p.energies.is_null()) energies = p.energies;
    have = true;
  }
  json sim_json() const {
    json j = {{"phase", to_string(latest.phase)},
              {"phase_step", latest.phase_step},
              {"phase_steps", latest.phase_steps},
              {"step", latest.step},
              {"total_steps", latest.total_steps},
              {"time", latest.time},
              {"t_end", latest.t_end},
              {"dt", dt},
              {"particles", latest.particles},
              {"energy_rel_drift", latest.energy_rel_drift},
              {"steps_per_second", rate > 0 ? rate : latest.steps_per_second}};
    if (energies.is_object()) j.update(energies);  // the energy.csv names
    return j;
  }
  /// Steps of all phases done over their bound; below 100 until the run has ended.
  int percent() const {
    double f = latest.work_total > 0
                   ? static_cast<double>(latest.work_done) / static_cast<double>(latest.work_total)
                   : 0.0;
    if (!std::isfinite(f)) f = 0;
    return static_cast<int>(std::floor(100.0 * std::clamp(f, 0.0, 0.99)));
  }
  std::string message() const {
    if (latest.phase == RunPhase::Deformation)
      return "deformation: step " + std::to_string(latest.phase_step) + " of at most " +
             std::to_string(latest.phase_steps);
    return "step " + std::to_string(latest.step) + " of " + std::to_string(latest.total_steps);
  }
  void update_rate() {
    if (rate_work >= 0 && latest.work_done > rate_work && latest.wall_seconds > rate_wall) {
      const double inst = static_cast<double>(latest.work_done - rate_work) /
                          (latest.wall_seconds - rate_wall);
      rate = rate > 0 ? 0.7 * rate + 0.3 * inst : inst;
    }
    if (rate_work < 0 || latest.work_done > rate_work) {
      rate_work = latest.work_done;
      rate_wall = latest.wall_seconds;
    }
    if (rate <= 0 && latest.steps_per_second > 0) rate = latest.steps_per_second;
  }
  std::optional<double> eta() const {
    if (rate <= 0 || latest.work_total <= 0) return std::nullopt;
    return std::max(0.0, static_cast<double>(latest.work_total - latest.work_done) / rate);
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
      if (options_.reserve && !options_.reserve->held() && options_.reserve->restore())
        log_line("worker", "disk reserve restored");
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
  const fs::path dir = artifacts_.job_dir(id);
  JobLog job_log(artifacts_.log_file(id), 1 << 20, options_.log_progress_every_ms);
  // A later attempt continues from the checkpoint when the earlier one left one; without it
  // (killed before its first checkpoint, checkpoint_every 0, stopped while deforming) it
  // starts again from step 0 and says so.
  std::error_code ec;
  const bool resume = job.attempts > 1 && fs::is_regular_file(dir / "checkpoint.bin", ec);
  const std::string start = job.attempts <= 1 ? "starting"
                            : resume          ? "resuming from its checkpoint"
                                              : "restarting from step 0 (no checkpoint was written)";
  log_line("job", id + " running attempt=" + std::to_string(job.attempts) + " worker=" + worker +
                      " (" + start + ")");
  job_log.event("attempt " + std::to_string(job.attempts) + " on " + worker + ": " + start);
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
  // Messages clients see name files relative to the job's folder and never the data directory.
  auto client_text = [&](std::string text) {
    return hide_path(hide_path(std::move(text), dir, ""), artifacts_.root(), "<data>");
  };
  // A store write that records how the run ended: when it fails (a full disk), the disk
  // reserve is released once and the write tried again at once; other retries are the caller's.
  bool reserve_released = false;
  auto recording = [&](const std::function<void()>& write) {
    return [&, write] {
      try {
        write();
      } catch (const std::exception& e) {
        if (reserve_released || !options_.reserve || !options_.reserve->release()) throw;
        reserve_released = true;
        log_line("job", id + " cannot record the end of the run (" + e.what() +
                            "): released the disk reserve, trying again");
        write();
      }
    };
  };

  auto finish = [&](Outcome o, const std::string& what) {
    o.wall_seconds = total_wall();
    if (o.failure_reason) o.failure_reason = client_text(*o.failure_reason);
    o.message = client_text(o.message);
    job_log.event(o.message);
    bool held = false;
    if (!until_answered(recording([&] { held = store_.finish(lease, o); }), lease_end(),
                        id + " cannot record the end of the run (" + what + ")"))
      log_line("job", id + " left for the lease reaper: it resumes from its checkpoint elsewhere");
    else if (held)
      log_line("job", id + " " + to_string(o.status) + " " + what);
    else
      log_line("job", id + " finished by " + worker + " after its lease was lost: " + what);
  };

  Tracker tracker;
  StopReason reason = StopReason::None;
  std::uintmax_t quota_used = 0;
  RunResult result;
  try {
    const RunConfig config = RunConfig::from_json(job.config);
    tracker.dt = config.physics.dt;
    std::unique_ptr<FrameSink> sink = frames_ ? frames_(config) : nullptr;

    auto last_beat = Clock::now() - std::chrono::milliseconds(options_.heartbeat_ms);
    RunHooks hooks;
    hooks.on_progress = [&](const Progress& p) {
      std::lock_guard<std::mutex> lock(tracker.mutex);
      tracker.take(p);
    };
    bool heartbeat_failing = false;
    // Every heartbeat_ms: the disk quota, the disk reserve, progress to the store and the log.
    auto beat = [&] {
      last_beat = Clock::now();
      if (options_.max_job_bytes > 0) {
        quota_used = artifacts_.disk_usage(id);
        if (quota_used > options_.max_job_bytes) {
          reason = StopReason::DiskQuota;
          return;
        }
      }
      if (options_.reserve && !options_.reserve->held() && options_.reserve->restore())
        log_line("worker", "disk reserve restored");
      ProgressUpdate u;
      {
        std::lock_guard<std::mutex> lock(tracker.mutex);
        if (tracker.have) {
          tracker.update_rate();
          u.progress = tracker.percent();
          u.message = tracker.message();
          u.sim = tracker.sim_json();
          u.eta_seconds = tracker.eta();
        } else {
          u.progress = job.progress;
          u.message = start;
        }
      }
      u.wall_seconds = total_wall();
      job_log.progress(u.message + " (" + std::to_string(u.progress) + "%)");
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
        return;
      }
      if (!state.held) throw LeaseLost{"the store says another worker holds it now"};
      if (heartbeat_failing) log_line("job", id + " heartbeat renewed again");
      heartbeat_failing = false;
      renewed_at = sent;
      if (state.cancel_requested) reason = StopReason::Cancel;
    };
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
          seconds_since(last_beat) * 1000 >= static_cast<double>(options_.heartbeat_ms))
        beat();
      return reason != StopReason::None;
    };
    hooks.frames = sink.get();
    hooks.threads = options_.threads_per_job;
    hooks.resume = resume;
    if (config.initial.from_job)
      hooks.start_checkpoint = artifacts_.job_dir(*config.initial.from_job) / "checkpoint.bin";
    result = runner_(config, dir, hooks);
  } catch (const LeaseLost& lost) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      active_.erase(id);
    }
    job_log.event("stopped: its lease was lost (" + lost.why + "); it resumes elsewhere");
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
  auto fail = [&](const std::string& kind, const std::string& why) {
    o.status = JobStatus::Failed;
    o.failure_kind = kind;
    o.failure_reason = why;
    o.message = "failed: " + why;
    finish(o, "kind=" + kind + " reason=" + why + " " + summary.str());
  };
  // A release at shutdown or when the store is out of reach: where the next attempt starts.
  auto release = [&](const std::string& why, Clock::time_point deadline) {
    const std::string next = fs::is_regular_file(dir / "checkpoint.bin", ec)
                                 ? "resumes from its last checkpoint"
                                 : "starts again from step 0 (no checkpoint yet)";
    job_log.event(why + "; " + next);
    bool held = false;
    return until_answered(recording([&] { held = store_.release(lease, why + "; " + next, total_wall()); }),
                          deadline, id + " cannot release") &&
           held;
  };
  switch (result.status) {
    case RunStatus::Completed:
      o.status = JobStatus::Successful;
      o.progress = 100;
      o.message = result.message.empty() ? "completed" : result.message;
      for (const auto& note : result.notes) o.message += "; " + note;
      finish(o, summary.str());
      return;
    case RunStatus::Failed: return fail(to_string(result.failure_kind), result.message);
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
      return fail("timeout", why.str());
    }
    case StopReason::DiskQuota:
      return fail("resource", "the job's files reached " + format_bytes(static_cast<double>(quota_used)) +
                                  ", over its disk quota of " +
                                  format_bytes(static_cast<double>(options_.max_job_bytes)) + " (step " +
                                  std::to_string(result.steps_done) + ")");
    case StopReason::Shutdown:
      if (release("interrupted by server shutdown",
                  std::min(lease_end(), Clock::now() + std::chrono::seconds(5))))
        log_line("job", id + " accepted (released at shutdown, resumable) " + summary.str());
      return;
    case StopReason::Unrenewable:
      if (release("its worker lost the job store", lease_end()))
        log_line("job", id + " released: the lease could not be renewed " + summary.str());
      else
        log_line("job", id + " stopped at a checkpoint, lease unrenewable: left for the lease "
                             "reaper " + summary.str());
      return;
    case StopReason::None: return fail("internal", "the run stopped without being asked to");
  }
}

}  // namespace sphdrop::jobs
