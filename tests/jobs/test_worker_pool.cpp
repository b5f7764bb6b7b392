// WorkerPool with a scripted runner: how run results and stop reasons become job states.
// (The real run_simulation is exercised end to end in tests/server.)
#include "jobs/job_log.h"
#include "jobs/job_service.h"
#include "jobs/sqlite_job_store.h"
#include "jobs/worker_pool.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <fstream>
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
  bool checkpoint_on_stop = true;  // like run_simulation in its run phase
  long deformation_steps = 0;      // steps reported as the deformation phase first
  long bytes_per_step = 0;         // appended to out/blob.bin every step
  std::string failure_message = "scripted failure";
  std::atomic<int> calls{0};
  std::atomic<bool> last_resume{false};

  Runner runner() {
    return [this](const RunConfig&, const std::filesystem::path& out, const RunHooks& hooks) {
      ++calls;
      last_resume = hooks.resume;
      if (throw_at_start) throw std::runtime_error("boom");
      RunResult r;
      for (long s = 0; s < steps; ++s) {
        if (hooks.should_stop && hooks.should_stop()) {
          if (checkpoint_on_stop) {
            std::filesystem::create_directories(out);
            std::ofstream(out / "checkpoint.bin") << s;
          }
          r.status = RunStatus::Stopped;
          r.steps_done = s;
          return r;
        }
        if (fail && s == 10) {
          r.status = RunStatus::Failed;
          r.failure_kind = *fail;
          r.message = failure_message;
          return r;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        if (bytes_per_step > 0) {
          std::filesystem::create_directories(out);
          std::ofstream(out / "blob.bin", std::ios::app) << std::string(static_cast<size_t>(bytes_per_step), 'x');
        }
        Progress p;
        p.work_done = s + 1;
        p.work_total = steps;
        if (s < deformation_steps) {
          p.phase = RunPhase::Deformation;
          p.phase_step = s + 1;
          p.phase_steps = deformation_steps;
          if (hooks.on_progress) hooks.on_progress(p);
          continue;
        }
        p.phase_step = p.step = s + 1 - deformation_steps;
        p.phase_steps = p.total_steps = steps - deformation_steps;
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

namespace {

std::string job_log(const Rig& rig, const std::string& id) {
  return JobLog::tail(rig.artifacts.log_file(id), 0);
}

}  // namespace

TEST_CASE("a later attempt without a checkpoint restarts from step 0 and says so", "[pool]") {
  Rig rig;
  rig.script.steps = 100000;
  rig.script.checkpoint_on_stop = false;  // as with checkpoint_every 0 after a kill -9
  rig.start();
  const auto id = rig.submit("00000000000000f2");
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Running; }, 5));
  rig.pool->shutdown();
  REQUIRE(rig.status(id) == JobStatus::Accepted);
  rig.script.steps = 50;
  rig.start();
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Successful; }, 5));
  CHECK_FALSE(rig.script.last_resume);
  const std::string log = job_log(rig, id);
  CHECK(log.find("attempt 2 on local/w0: restarting from step 0 (no checkpoint was written)") != std::string::npos);
  CHECK(log.find("resuming") == std::string::npos);
}

TEST_CASE("the deformation phase is in the stored progress, which counts every phase", "[pool]") {
  Rig rig;
  rig.script.steps = 3000;
  rig.script.deformation_steps = 2500;
  rig.start();
  const auto id = rig.submit("00000000000000f3");
  json sim;
  std::string message;
  int progress = -1;
  REQUIRE(eventually([&] {
    auto j = rig.store.get(id, Viewer::all());
    if (j->sim.is_null() || j->sim["phase"] != "deformation" || j->sim["phase_step"] < 200) return false;
    sim = j->sim;
    message = j->message;
    progress = j->progress;
    return true;
  }, 10));
  CHECK(message.rfind("deformation: step ", 0) == 0);
  CHECK(message.find("of at most 2500") != std::string::npos);
  CHECK(sim["phase_steps"] == 2500);
  CHECK(progress == static_cast<int>(100 * sim["phase_step"].get<double>() / 3000));
  REQUIRE(eventually([&] { return rig.store.get(id, Viewer::all())->sim.value("phase", "") == "run"; }, 10));
  CHECK(rig.store.get(id, Viewer::all())->message.rfind("step ", 0) == 0);
  CHECK(rig.store.get(id, Viewer::all())->progress >= 83);  // 2500 of 3000 steps were the deformation
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Successful; }, 10));
}

TEST_CASE("a job over its disk quota fails as resource with the bytes and the quota", "[pool]") {
  Rig rig;
  rig.script.steps = 100000;
  rig.script.bytes_per_step = 4096;
  WorkerOptions o;
  o.max_job_bytes = 400 * 1024;
  rig.start(o);
  const auto id = rig.submit("00000000000000f4");
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Failed; }, 10));
  const auto j = rig.store.get(id, Viewer::all());
  CHECK(j->failure_kind == "resource");
  CAPTURE(*j->failure_reason);
  CHECK(j->failure_reason->find("over its disk quota of 409600 bytes") != std::string::npos);
  // stopped within a few heartbeats of crossing it
  CHECK(rig.artifacts.disk_usage(id) < 4 * o.max_job_bytes);
  CHECK(job_log(rig, id).find("disk quota") != std::string::npos);
}

TEST_CASE("failure reasons name no server path", "[pool]") {
  Rig rig;
  rig.script.fail = FailureKind::Resource;
  const std::string dir = (rig.artifacts.job_dir("00000000000000f5")).string();
  rig.script.failure_message = dir + "/particles/particles_00000010.vtp: write failed; also " +
                               rig.artifacts.root().string() + "/other";
  rig.start();
  const auto id = rig.submit("00000000000000f5");
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Failed; }, 5));
  const auto j = rig.store.get(id, Viewer::all());
  CAPTURE(*j->failure_reason);
  CHECK(j->failure_reason->find(rig.dir.path().string()) == std::string::npos);
  CHECK(j->message.find(rig.dir.path().string()) == std::string::npos);
  CHECK(*j->failure_reason == "particles/particles_00000010.vtp: write failed; also <data>/other");
}

TEST_CASE("the job's log has its attempts, progress and end", "[pool]") {
  Rig rig;
  rig.script.steps = 300;
  rig.script.fail = FailureKind::Numerical;
  WorkerOptions o;
  o.log_progress_every_ms = 0;
  rig.start(o);
  const auto id = rig.submit("00000000000000f6");
  REQUIRE(eventually([&] { return rig.status(id) == JobStatus::Failed; }, 5));
  const std::string log = job_log(rig, id);
  CAPTURE(log);
  CHECK(log.find("attempt 1 on local/w0: starting") != std::string::npos);
  CHECK(log.find("failed: scripted failure") != std::string::npos);
  // hidden from the outputs
  for (const auto& e : rig.artifacts.list(id)) CHECK(e.name != JobLog::kFileName);
  // at most max_bytes of progress lines
  TempDir d("log");
  JobLog capped(d.path() / "log", 200, 0);
  for (int i = 0; i < 100; ++i) capped.progress("step " + std::to_string(i) + " of 100");
  capped.event("successful");
  const std::string text = JobLog::tail(d.path() / "log", 0);
  CHECK(text.size() < 400);
  CHECK(text.find("progress lines end here") != std::string::npos);
  CHECK(JobLog::tail(d.path() / "log", 1).find("successful") != std::string::npos);
}
