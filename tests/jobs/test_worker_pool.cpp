// WorkerPool with a scripted runner: how run results and stop reasons become job states.
// (The real run_simulation is exercised end to end in tests/server.)
#include "jobs/job_service.h"
#include "jobs/sqlite_job_store.h"
#include "jobs/worker_pool.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <thread>

using namespace sphdrop;
using namespace sphdrop::jobs;
using sphdrop::testing::TempDir;

namespace {

using Clock = std::chrono::steady_clock;

/// Polls `pred` every 10 ms for up to `seconds`.
template <class Pred>
bool eventually(Pred pred, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return pred();
}

/// A runner that "steps" every millisecond, reports progress, and obeys should_stop.
struct ScriptedRunner {
  long steps = 200;
  std::optional<FailureKind> fail;  // fail at step 10
  bool throw_at_start = false;
  std::atomic<int> calls{0};
  std::atomic<bool> last_resume{false};

  Runner runner() {
    return [this](const RunConfig&, const std::filesystem::path&, const RunHooks& hooks) {
      ++calls;
      last_resume = hooks.resume;
      if (throw_at_start) throw std::runtime_error("boom");
      RunResult r;
      for (long s = 0; s < steps; ++s) {
        if (hooks.should_stop && hooks.should_stop()) {
          r.status = RunStatus::Stopped;
          r.steps_done = s;
          return r;
        }
        if (fail && s == 10) {
          r.status = RunStatus::Failed;
          r.failure_kind = *fail;
          r.message = "scripted failure";
          return r;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        Progress p;
        p.step = s + 1;
        p.total_steps = steps;
        p.time = 0.005 * (s + 1);
        p.t_end = 0.005 * steps;
        p.wall_seconds = 0.001 * (s + 1);
        p.particles = 64;
        if (hooks.on_progress) hooks.on_progress(p);
      }
      r.steps_done = steps;
      r.message = "completed";
      return r;
    };
  }
};

struct Rig {
  TempDir dir{"pool"};
  SqliteJobStore store{dir.path() / "jobs.db"};
  ArtifactStore artifacts{dir.path() / "jobs"};
  ScriptedRunner script;
  std::unique_ptr<WorkerPool> pool;

  void start(WorkerOptions o = {}) {
    o.heartbeat_ms = 20;
    o.idle_poll_ms = 20;
    pool = std::make_unique<WorkerPool>(store, artifacts, script.runner(), nullptr, o);
    pool->start();
  }
  std::string submit(const std::string& id) {
    NewJob j;
    j.id = id;
    j.process_id = "sph-drop";
    j.request = json::object();
    j.config = {{"initial", {{"lattice", {8, 8}}}}, {"time", {{"steps", 200}}}};
    j.particles = 64;
    j.steps = 200;
    REQUIRE(store.submit(j, SubmitLimits{}).job);
    if (pool) pool->wake();
    return id;
  }
  JobStatus status(const std::string& id) { return store.get(id, Viewer::all())->status; }
};

}  // namespace

TEST_CASE("a completed run becomes successful with progress 100 and its sim block", "[pool]") {
  Rig rig;
  rig.start();
  const auto id = rig.submit("00000000000000a1");
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Successful; }, 5));
  auto j = rig.store.get(id, Viewer::all());
  CHECK(j->progress == 100);
  CHECK(j->sim["step"] == 200);
  CHECK(j->sim["particles"] == 64);
  CHECK(j->wall_seconds > 0);
  CHECK_FALSE(rig.script.last_resume);
}

TEST_CASE("run failures keep their kind and reason", "[pool]") {
  for (auto kind : {FailureKind::Numerical, FailureKind::Input, FailureKind::Resource}) {
    Rig rig;
    rig.script.fail = kind;
    rig.start();
    const auto id = rig.submit("00000000000000b1");
    REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Failed; }, 5));
    auto j = rig.store.get(id, Viewer::all());
    CHECK(j->failure_kind == std::string(to_string(kind)));
    CHECK(j->failure_reason == "scripted failure");
  }
}

TEST_CASE("an exception in the runner is an internal failure and the worker lives on", "[pool]") {
  Rig rig;
  rig.script.throw_at_start = true;
  rig.start();
  const auto a = rig.submit("00000000000000c1");
  REQUIRE(eventually([&] { return rig.status(a) == JobStatus::Failed; }, 5));
  CHECK(rig.store.get(a, Viewer::all())->failure_kind == "internal");
  rig.script.throw_at_start = false;
  const auto b = rig.submit("00000000000000c2");
  REQUIRE(eventually([&] { return rig.status(b) == JobStatus::Successful; }, 5));
  CHECK(rig.pool->alive() == 1);
}

TEST_CASE("an invalid stored configuration fails as input", "[pool]") {
  Rig rig;
  rig.start();
  NewJob j;
  j.id = "00000000000000c3";
  j.process_id = "sph-drop";
  j.request = json::object();
  j.config = {{"time", {{"steps", -1}}}};
  REQUIRE(rig.store.submit(j, SubmitLimits{}).job);
  rig.pool->wake();
  REQUIRE(eventually([&] { return rig.status(j.id) == JobStatus::Failed; }, 5));
  CHECK(rig.store.get(j.id, Viewer::all())->failure_kind == "input");
}

TEST_CASE("the wall-time limit fails a job with kind timeout", "[pool]") {
  Rig rig;
  rig.script.steps = 100000;
  WorkerOptions o;
  o.max_wall_seconds = 0.2;
  rig.start(o);
  const auto id = rig.submit("00000000000000d1");
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Failed; }, 5));
  auto j = rig.store.get(id, Viewer::all());
  CHECK(j->failure_kind == "timeout");
  CHECK(j->failure_reason->find("wall-time limit") != std::string::npos);
}

TEST_CASE("a cancel through the store stops the run within a second: dismissed", "[pool]") {
  Rig rig;
  rig.script.steps = 100000;
  rig.start();
  const auto id = rig.submit("00000000000000e1");
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Running; }, 5));
  const auto t0 = Clock::now();
  rig.store.request_cancel(id, Viewer::all());  // no fast path: only the heartbeat sees it
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Dismissed; }, 1.0));
  CHECK(std::chrono::duration<double>(Clock::now() - t0).count() < 1.0);
}

TEST_CASE("shutdown gives running jobs back to the queue, the next claim resumes", "[pool]") {
  Rig rig;
  rig.script.steps = 100000;
  rig.start();
  const auto id = rig.submit("00000000000000f1");
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Running; }, 5));
  rig.pool->shutdown();
  auto j = rig.store.get(id, Viewer::all());
  CHECK(j->status == JobStatus::Accepted);
  CHECK(j->attempts == 1);
  CHECK(j->message.find("shutdown") != std::string::npos);
  CHECK(rig.pool->alive() == 0);

  rig.script.steps = 50;
  rig.start();
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Successful; }, 5));
  CHECK(rig.script.last_resume);
  CHECK(rig.store.get(id, Viewer::all())->attempts == 2);
}
