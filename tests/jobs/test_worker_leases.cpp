// WorkerPool and its leases when the store fails: a short outage is ridden out (the lease is
// renewed afterwards), an unrenewable lease stops the run at a checkpoint and leaves the job to
// the reaper, a lost lease aborts the run without its stop-time writes, --max-jobs ends the
// pool. The store is a real SqliteJobStore behind a switch that makes calls fail as an
// unreachable database does (StoreError).
#include "jobs/sqlite_job_store.h"
#include "jobs/worker_pool.h"
#include "eventually.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <thread>

using namespace sphdrop;
using namespace sphdrop::jobs;
using sphdrop::testing::eventually;
using sphdrop::testing::TempDir;

namespace {

using Clock = std::chrono::steady_clock;

/// The real store, with switches that make calls throw as if the database were unreachable.
class SwitchedStore final : public JobStore {
 public:
  explicit SwitchedStore(JobStore& inner) : s_(inner) {}
  std::atomic<bool> down{false};             // every call fails
  std::atomic<bool> heartbeats_down{false};  // heartbeats fail, the rest works
  std::atomic<int> failed_calls{0};

  std::string describe() const override { return s_.describe(); }
  SubmitResult submit(const NewJob& j, const SubmitLimits& l) override { gate(); return s_.submit(j, l); }
  SubmitResult submit_sweep(const NewJob& j, const std::vector<NewJob>& c, const SubmitLimits& l) override {
    gate();
    return s_.submit_sweep(j, c, l);
  }
  void set_submit_listener(std::function<void()> f) override { s_.set_submit_listener(std::move(f)); }
  std::optional<JobRecord> get(const std::string& id, const Viewer& v) override { gate(); return s_.get(id, v); }
  ListPage list(const ListQuery& q) override { gate(); return s_.list(q); }
  std::optional<Tombstone> tombstone(const std::string& id, const Viewer& v) override { gate(); return s_.tombstone(id, v); }
  std::optional<long> queue_position(const std::string& id, const Viewer& v) override { gate(); return s_.queue_position(id, v); }
  JobCounts count(const CountQuery& q) override { gate(); return s_.count(q); }
  std::optional<JobRecord> request_cancel(const std::string& id, const Viewer& v) override { gate(); return s_.request_cancel(id, v); }
  RemoveResult remove(const std::string& id, const Viewer& v) override { gate(); return s_.remove(id, v); }
  std::vector<std::string> purge_finished(Millis t, int n) override { gate(); return s_.purge_finished(t, n); }
  int forget_tombstones(Millis t) override { gate(); return s_.forget_tombstones(t); }
  std::optional<JobRecord> claim(const ClaimRequest& r) override { gate(); return s_.claim(r); }
  LeaseState heartbeat(const Lease& l, Millis ms, const ProgressUpdate& u) override {
    if (heartbeats_down) fail();
    gate();
    return s_.heartbeat(l, ms, u);
  }
  bool finish(const Lease& l, const Outcome& o) override { gate(); return s_.finish(l, o); }
  bool release(const Lease& l, const std::string& m, double w) override { gate(); return s_.release(l, m, w); }
  int requeue_expired() override { gate(); return s_.requeue_expired(); }
  int requeue_all_running(const std::string& m) override { gate(); return s_.requeue_all_running(m); }
  std::vector<ClaimRecord> claim_history(const std::optional<std::string>& id) override { gate(); return s_.claim_history(id); }

 private:
  void gate() {
    if (down) fail();
  }
  [[noreturn]] void fail() {
    ++failed_calls;
    throw StoreError("job store: test switch: unreachable");
  }
  JobStore& s_;
};

/// Steps every millisecond (one long step at `long_step_at`), reports progress, and counts how
/// each run ended: `stopped` when should_stop said so (where run_simulation writes its
/// stop-time checkpoint), `completed`; an abort (an exception through it) counts neither.
struct Runner {
  long steps = 400;
  long long_step_at = -1;
  int long_step_ms = 0;
  std::atomic<int> calls{0}, stopped{0}, completed{0};
  std::atomic<long> step{0};
  std::atomic<bool> last_resume{false};

  jobs::Runner runner() {
    return [this](const RunConfig&, const std::filesystem::path&, const RunHooks& hooks) {
      ++calls;
      last_resume = hooks.resume;
      RunResult r;
      for (long s = 0; s < steps; ++s) {
        if (hooks.should_stop && hooks.should_stop()) {
          ++stopped;
          r.status = RunStatus::Stopped;
          r.steps_done = s;
          return r;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(s == long_step_at ? long_step_ms : 1));
        step = s + 1;
        Progress p;
        p.step = s + 1;
        p.total_steps = steps;
        p.wall_seconds = 0.001 * (s + 1);
        if (hooks.on_progress) hooks.on_progress(p);
      }
      ++completed;
      r.steps_done = steps;
      return r;
    };
  }
};

struct Rig {
  TempDir dir{"leases"};
  SqliteJobStore real{dir.path() / "jobs.db"};
  SwitchedStore store{real};
  ArtifactStore artifacts{dir.path() / "jobs"};
  Runner script;
  std::unique_ptr<WorkerPool> pool;

  void start(Millis lease_ms, int workers = 1, long max_jobs = 0) {
    WorkerOptions o;
    o.workers = workers;
    o.lease_ms = lease_ms;
    o.heartbeat_ms = 20;
    o.idle_poll_ms = 20;
    o.reap_every_ms = 50;
    o.max_jobs = max_jobs;
    pool = std::make_unique<WorkerPool>(store, artifacts, script.runner(), nullptr, o);
    pool->start();
  }
  std::string submit(const std::string& id) {
    NewJob j;
    j.id = id;
    j.process_id = "sph-drop";
    j.request = json::object();
    j.config = {{"initial", {{"lattice", {8, 8}}}}, {"time", {{"steps", 400}}}};
    REQUIRE(real.submit(j, SubmitLimits{}).job);
    if (pool) pool->wake();
    return id;
  }
  JobRecord job(const std::string& id) { return *real.get(id, Viewer::all()); }
};

}  // namespace

TEST_CASE("a store outage shorter than 3/4 of the lease is ridden out: one attempt, renewed",
          "[pool][lease]") {
  Rig rig;
  rig.script.steps = 600;
  rig.start(2000);  // margins for a loaded machine: the outage is 250 ms, the fence 1.5 s
  const auto id = rig.submit("00000000000000a1");
  REQUIRE(eventually([&] { return rig.script.step >= 50; }, 5));
  rig.store.down = true;
  std::this_thread::sleep_for(std::chrono::milliseconds(250));  // well inside 1.5 s
  rig.store.down = false;
  REQUIRE(eventually([&] { return rig.job(id).status == JobStatus::Successful; }, 10));
  CHECK(rig.store.failed_calls > 0);  // heartbeats did fail meanwhile
  CHECK(rig.job(id).attempts == 1);
  CHECK(rig.script.calls == 1);
  CHECK(rig.script.stopped == 0);
}

TEST_CASE("an unrenewable lease stops the run at a checkpoint; the job resumes after the reaper",
          "[pool][lease]") {
  Rig rig;
  rig.script.steps = 100000;
  rig.start(1000);
  const auto id = rig.submit("00000000000000b1");
  REQUIRE(eventually([&] { return rig.script.step >= 20; }, 5));
  rig.store.down = true;
  const auto t0 = Clock::now();
  REQUIRE(eventually([&] { return rig.script.stopped == 1; }, 5));  // stop-time checkpoint
  const double stopped_after = std::chrono::duration<double>(Clock::now() - t0).count();
  CHECK(stopped_after < 1.0);  // before the lease could end
  REQUIRE(eventually([&] { return rig.pool->busy() == 0; }, 5));  // gave up releasing it
  CHECK(rig.job(id).status == JobStatus::Running);  // not released: the store was away
  rig.script.steps = 50;
  rig.store.down = false;
  // the lease runs out, the pool's reaper re-queues the job, a worker resumes it
  REQUIRE(eventually([&] { return rig.job(id).status == JobStatus::Successful; }, 10));
  CHECK(rig.job(id).attempts == 2);
  CHECK(rig.script.last_resume);
  const auto history = rig.real.claim_history(id);
  REQUIRE(history.size() == 2);
  CHECK(history[0].how == "expired");
}

TEST_CASE("a lease found lost aborts the run without its stop-time writes", "[pool][lease]") {
  Rig rig;
  rig.script.steps = 100000;
  rig.start(60'000);
  const auto id = rig.submit("00000000000000c1");
  REQUIRE(eventually([&] { return rig.script.step >= 20; }, 5));
  // during a partition the job is re-queued and another worker takes it
  rig.store.heartbeats_down = true;
  REQUIRE(rig.real.requeue_all_running("taken over") == 1);
  REQUIRE(rig.real.claim(ClaimRequest{"intruder", 60'000, {}}));
  rig.store.heartbeats_down = false;  // the next heartbeat learns it
  REQUIRE(eventually([&] { return rig.pool->busy() == 0; }, 5));
  CHECK(rig.script.stopped == 0);    // no checkpoint written into the intruder's directory
  CHECK(rig.script.completed == 0);
  const auto j = rig.job(id);
  CHECK(j.status == JobStatus::Running);
  CHECK(j.worker == "intruder");
  CHECK(j.attempts == 2);
  CHECK(rig.pool->alive() == 1);  // the worker lives on and takes other jobs
  rig.script.steps = 10;
  const auto next = rig.submit("00000000000000c2");
  REQUIRE(eventually([&] { return rig.job(next).status == JobStatus::Successful; }, 5));
}

TEST_CASE("a lease left unrenewed for its whole length aborts at the next step", "[pool][lease]") {
  Rig rig;
  rig.script.steps = 1000;
  rig.script.long_step_at = 1;    // a step (or a frozen process) longer than the lease
  rig.script.long_step_ms = 2500;
  rig.store.heartbeats_down = true;
  rig.start(1500, 1, /*max_jobs=*/1);  // once aborted, the worker does not claim it again
  const auto id = rig.submit("00000000000000d1");
  REQUIRE(eventually([&] { return rig.script.calls >= 1 && rig.pool->busy() == 0; }, 10));
  CHECK(rig.script.calls == 1);
  CHECK(rig.script.stopped == 0);
  CHECK(rig.script.completed == 0);
  CHECK(rig.script.step == 2);  // aborted right after the long step
  CHECK(rig.job(id).status != JobStatus::Successful);
}

TEST_CASE("max_jobs: the pool claims that many jobs in all, then its threads end", "[pool]") {
  Rig rig;
  rig.script.steps = 20;
  for (int i = 1; i <= 5; ++i) rig.submit("00000000000000e" + std::to_string(i));
  rig.start(60'000, 2, 3);
  REQUIRE(eventually([&] { return rig.pool->exhausted(); }, 10));
  CHECK(rig.script.completed == 3);
  const auto c = rig.real.count(CountQuery{});
  CHECK(c.successful == 3);
  CHECK(c.accepted == 2);
  CHECK(rig.pool->alive() == 0);
}
