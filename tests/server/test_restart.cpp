// The service as a process (`sphdrop serve`): SIGKILL in the middle of a job, start again on the
// same data directory, and the job resumes from its checkpoint and ends in exactly the state of
// an uninterrupted run; SIGTERM drains (exit 0) and leaves the job resumable.
#include "core/config/run_config.h"
#include "core/io/checkpoint.h"
#include "core/run/run_driver.h"
#include "jobs/sqlite_job_store.h"
#include "live_service.h"
#include "server_process.h"

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

using namespace sphdrop;
using namespace sphdrop::testing;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// energy.csv rows without the wall-clock column (the last one).
std::vector<std::string> rows_without_wall(const std::string& csv) {
  std::vector<std::string> out;
  std::stringstream ss(csv);
  for (std::string l; std::getline(ss, l);)
    if (!l.empty()) out.push_back(l.substr(0, l.rfind(',')));
  return out;
}

/// Full rows (wall clock included) whose step is <= `max_step`.
std::vector<std::string> rows_up_to(const std::string& csv, long max_step) {
  std::vector<std::string> out;
  std::stringstream ss(csv);
  std::string l;
  std::getline(ss, l);  // header
  while (std::getline(ss, l))
    if (!l.empty() && std::stol(l.substr(0, l.find(','))) <= max_step) out.push_back(l);
  return out;
}

json drop_run(long steps) {
  return {{"initial", {{"lattice", {16, 16}}}},
          {"kernel", {{"adke", {{"k", 0.9}, {"sensitivity", 0.6}}}}},
          {"time", {{"steps", steps}}},
          {"output", {{"energy_every", 50}, {"snapshot_every", 2000}, {"frame_every", 0},
                      {"checkpoint_every", 250}}}};
}

}  // namespace

TEST_CASE("kill -9 during a job: after a restart it resumes and ends exactly like an "
          "uninterrupted run", "[restart]") {
  TempDir dir("restart");
  // long enough that a much faster engine still has most of the run left at the kill
  const long steps = 24000;
  const json cfg = drop_run(steps);

  // the uninterrupted reference, one thread like the server's worker
  RunHooks ref_hooks;
  ref_hooks.threads = 1;
  const RunResult ref = run_simulation(RunConfig::from_json(cfg), dir.path() / "reference", ref_hooks);
  REQUIRE(ref.status == RunStatus::Completed);

  const fs::path data = dir.path() / "data", log = dir.path() / "serve.log";
  std::string id, queued;
  {
    ServerProcess first(data, log);
    auto c = first.client();
    id = submit(c, cfg);
    queued = submit(c, {{"initial", {{"lattice", {6, 6}}}}, {"time", {{"steps", 100}}}});
    REQUIRE(eventually([&] {
      auto r = c.Get(("/jobs/" + id).c_str());
      return r && r->status == 200 && json::parse(r->body)["sim"].value("step", 0L) >= 2000;
    }, 60));
    first.kill9();
  }
  const fs::path job_dir = data / "jobs" / id;
  const long ck_step = read_checkpoint<2>(job_dir / "checkpoint.bin").step;
  INFO("checkpoint at kill: step " << ck_step);
  REQUIRE(ck_step >= 1750);
  REQUIRE(ck_step < steps);
  const auto rows_before_kill = rows_up_to(slurp(job_dir / "energy.csv"), ck_step);
  {
    jobs::SqliteJobStore store(data / "jobs.db");  // what the dead process left behind
    CHECK(store.get(id, jobs::Viewer::all())->status == jobs::JobStatus::Running);
    CHECK(store.get(queued, jobs::Viewer::all())->status == jobs::JobStatus::Accepted);
  }

  ServerProcess second(data, log);
  auto c = second.client();
  const json done = wait_status(c, id, {"successful", "failed"}, 90);
  REQUIRE(done["status"] == "successful");
  CHECK(done["attempts"] == 2);
  CHECK(done["sim"]["step"] == steps);
  CHECK(wait_status(c, queued, {"successful", "failed"}, 30)["status"] == "successful");

  // the same final state, bit for bit
  const fs::path ref_dir = dir.path() / "reference";
  CHECK(slurp(job_dir / "checkpoint.bin") == slurp(ref_dir / "checkpoint.bin"));
  char last_vtp[64];
  std::snprintf(last_vtp, sizeof last_vtp, "particles/particles_%08ld.vtp", steps);
  REQUIRE(fs::exists(job_dir / last_vtp));
  CHECK(slurp(job_dir / last_vtp) == slurp(ref_dir / last_vtp));
  // the same energy log (apart from wall-clock times), and the rows up to the checkpoint are
  // the first process's own: the job resumed, it did not start over
  CHECK(rows_without_wall(slurp(job_dir / "energy.csv")) == rows_without_wall(slurp(ref_dir / "energy.csv")));
  CHECK(rows_up_to(slurp(job_dir / "energy.csv"), ck_step) == rows_before_kill);
  CHECK(slurp(log).find("re-queued") != std::string::npos);
  CHECK(second.terminate(20) == 0);
}

TEST_CASE("SIGTERM drains: exit 0, the running job back in the queue, resumed at the next start",
          "[restart]") {
  TempDir dir("sigterm");
  const fs::path data = dir.path() / "data", log = dir.path() / "serve.log";
  const json cfg = drop_run(1000000);
  std::string id;
  long step_seen = 0;
  {
    ServerProcess server(data, log);
    auto c = server.client();
    id = submit(c, cfg);
    REQUIRE(eventually([&] {
      auto r = c.Get(("/jobs/" + id).c_str());
      step_seen = r && r->status == 200 ? json::parse(r->body)["sim"].value("step", 0L) : 0;
      return step_seen >= 1000;
    }, 60));
    const auto t0 = Clock::now();
    CHECK(server.terminate(20) == 0);
    const double drain = std::chrono::duration<double>(Clock::now() - t0).count();
    INFO("drain took " << drain << " s");
    CHECK(drain < 5.0);
  }
  const fs::path job_dir = data / "jobs" / id;
  const long ck_step = read_checkpoint<2>(job_dir / "checkpoint.bin").step;
  CHECK(ck_step >= step_seen);  // a checkpoint written when the run stopped
  {
    jobs::SqliteJobStore store(data / "jobs.db");
    const auto j = store.get(id, jobs::Viewer::all());
    CHECK(j->status == jobs::JobStatus::Accepted);
    CHECK(j->attempts == 1);
    CHECK(j->message.find("shutdown") != std::string::npos);
    CHECK_FALSE(j->failure_kind);
  }
  CHECK(slurp(log).find("SIGTERM: draining") != std::string::npos);
  const auto rows_before = rows_up_to(slurp(job_dir / "energy.csv"), ck_step);

  ServerProcess again(data, log);
  auto c = again.client();
  REQUIRE(eventually([&] {
    auto r = c.Get(("/jobs/" + id).c_str());
    if (!r || r->status != 200) return false;
    const json j = json::parse(r->body);
    return j["status"] == "running" && j["attempts"] == 2 && j["sim"].value("step", 0L) > ck_step + 200;
  }, 60));
  CHECK(rows_up_to(slurp(job_dir / "energy.csv"), ck_step) == rows_before);  // resumed
  auto d = c.Delete(("/jobs/" + id).c_str());  // answers at once; the worker stops right after
  REQUIRE(d);
  CHECK(d->status == 200);
  CHECK(wait_status(c, id, {"dismissed"}, 10)["status"] == "dismissed");
  CHECK(again.terminate(20) == 0);
}
