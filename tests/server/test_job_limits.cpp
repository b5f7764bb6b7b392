// Jobs-side hardening of the service (issue 9) over real HTTP: work in the deformation phase
// obeys progress, cancel, the wall-time limit and SIGTERM; submissions over a cost limit are
// refused naming it; a chained job's documents and failures carry no server path; only files
// the run wrote are served (never a hard link to the job store). Every case ends by checking
// that the server still answers /health within 1 s.
#include "live_service.h"
#include "server_process.h"

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

using namespace sphdrop;
using namespace sphdrop::testing;
namespace fs = std::filesystem;

namespace {

/// 100 increments x 1000 relaxation steps of 900 particles before the first time step: minutes.
json deforming_run() {
  return {{"initial", {{"lattice", {30, 30}}, {"aspect_ratio", 2.0}, {"deformation", "incremental"},
                       {"deformation_increments", 100}, {"deformation_relax_steps", 1000}}},
          {"time", {{"steps", 10}}},
          {"output", {{"frames", false}}}};
}

json small_run(int steps = 40) {
  return {{"initial", {{"lattice", {8, 8}}}},
          {"time", {{"steps", steps}}},
          {"output", {{"energy_every", 10}, {"snapshot_every", 20}, {"frame_every", 0},
                      {"checkpoint_every", 20}}}};
}

/// Polls the job until its sim block is in the deformation phase past `steps`.
json wait_deforming(httplib::Client& c, const std::string& id, long steps, double seconds) {
  json last;
  eventually([&] {
    auto r = c.Get(("/jobs/" + id).c_str());
    if (!r || r->status != 200) return false;
    last = json::parse(r->body);
    return last["sim"].is_object() && last["sim"].value("phase", "") == "deformation" &&
           last["sim"].value("phase_step", 0L) >= steps;
  }, seconds, 100);
  return last;
}

std::string text_of(httplib::Client& c, const std::string& path) {
  auto r = c.Get(path.c_str());
  return r && r->status == 200 ? r->body : "";
}

}  // namespace

TEST_CASE("a job in its deformation phase shows progress, heartbeats and obeys DELETE", "[http][limits]") {
  LiveService svc;
  auto c = svc.client();
  const std::string id = submit(c, deforming_run());
  const json first = wait_deforming(c, id, 20, 60);
  REQUIRE(first["sim"].value("phase", "") == "deformation");
  CHECK(first["message"].get<std::string>().rfind("deformation: step ", 0) == 0);
  CHECK(first["sim"]["phase_steps"] == 100000);
  const json later = wait_deforming(c, id, first["sim"]["phase_step"].get<long>() + 20, 30);
  CHECK(later["sim"]["phase_step"] > first["sim"]["phase_step"]);  // heartbeats keep coming
  const auto t0 = Clock::now();
  auto d = c.Delete(("/jobs/" + id).c_str());
  REQUIRE(d);
  CHECK(d->status == 200);
  const json end = wait_status(c, id, {"dismissed", "failed", "successful"}, 10);
  CHECK(end["status"] == "dismissed");
  CHECK(std::chrono::duration<double>(Clock::now() - t0).count() < 10);
  CHECK(text_of(c, "/jobs/" + id + "/outputs").find("checkpoint.bin") == std::string::npos);
  CHECK(healthy_within_1s(c));
}

TEST_CASE("the wall-time limit ends a job in its deformation phase", "[http][limits]") {
  ServiceOptions o;
  o.workers = 1;
  o.limits.max_wall_seconds = 2;
  LiveService svc(o);
  auto c = svc.client();
  const std::string id = submit(c, deforming_run());
  const json end = wait_status(c, id, {"failed", "successful", "dismissed"}, 30);
  REQUIRE(end["status"] == "failed");
  CHECK(end["failure"]["kind"] == "timeout");
  CHECK(healthy_within_1s(c));
}

TEST_CASE("cost limits are refused at submission with the limit named in the problem", "[http][limits]") {
  ServiceOptions o;
  o.start_workers = false;
  LiveService svc(o);
  auto c = svc.client();
  struct Case {
    const char* what;
    json inputs;
    const char* pointer;
    const char* limit;
  };
  const Case cases[] = {
      {"10^9 steps inside start-up",
       {{"initial", {{"lattice", {30, 30}}, {"aspect_ratio", 3.0}, {"deformation", "incremental"},
                     {"deformation_increments", 10000}, {"deformation_relax_steps", 100000}}},
        {"time", {{"steps", 1}}}},
       "/inputs/initial/deformation_relax_steps", "max_particle_steps"},
      {"impulse release of a large drop",
       {{"initial", {{"lattice", {140, 140}}, {"aspect_ratio", 2.0}, {"deformation", "impulse"}}},
        {"time", {{"steps", 1}}}},
       "/inputs/initial/deformation", "max_particle_steps"},
      {"a snapshot and a kept checkpoint every step",
       {{"time", {{"steps", 100000}}},
        {"output", {{"snapshot_every", 1}, {"checkpoint_every", 1}, {"keep_checkpoints", true}}}},
       "/inputs/output/snapshot_every", "max_job_bytes"},
      {"an 8192 x 8192 frame",
       {{"time", {{"steps", 1}}}, {"output", {{"frame", {{"width", 8192}, {"height", 8192}, {"particle_radius", 20}}}}}},
       "/inputs/output/frame/width", "max_frame_pixels"},
      {"huge discs",
       {{"time", {{"steps", 1}}}, {"output", {{"frame", {{"width", 2048}, {"height", 2048}, {"particle_radius", 20}}}}}},
       "/inputs/output/frame/particle_radius", "max_frame_paint"},
  };
  for (const auto& k : cases) {
    CAPTURE(k.what);
    auto r = c.Post("/processes/sph-drop/execution", submit_body(k.inputs), "application/json");
    REQUIRE(r);
    CHECK(r->status == 400);
    const json p = json::parse(r->body);
    bool found = false;
    for (const auto& e : p["errors"])
      if (e["pointer"] == k.pointer && e["detail"].get<std::string>().find(k.limit) != std::string::npos)
        found = true;
    CAPTURE(p.dump());
    CHECK(found);
  }
  auto jobs = json::parse(text_of(c, "/jobs"));
  CHECK(jobs["jobs"].empty());
  CHECK(healthy_within_1s(c));
}

TEST_CASE("a chained job's run.json and failure name the other job by ID, never by path", "[http][limits]") {
  LiveService svc;
  auto c = svc.client();
  const std::string parent = submit(c, small_run());
  REQUIRE(wait_status(c, parent, {"successful", "failed"}, 60)["status"] == "successful");
  const std::string child = submit(c, {{"initial", {{"from_job", parent}}}, {"time", {{"steps", 20}}},
                                       {"output", {{"frame_every", 0}}}});
  REQUIRE(wait_status(c, child, {"successful", "failed"}, 60)["status"] == "successful");
  const std::string run_json = text_of(c, "/jobs/" + child + "/outputs/run.json");
  REQUIRE_FALSE(run_json.empty());
  CHECK(run_json.find(svc.dir().string()) == std::string::npos);
  CHECK(json::parse(run_json)["config"]["initial"]["from_job"] == parent);
  CHECK(json::parse(run_json)["config"]["initial"]["from_checkpoint"].is_null());
  CHECK(text_of(c, "/jobs/" + child).find(svc.dir().string()) == std::string::npos);

  // the parent's checkpoint turns unreadable: the failure says so without the path
  std::ofstream(svc.artifacts().job_dir(parent) / "checkpoint.bin", std::ios::trunc) << "garbage";
  const std::string broken = submit(c, {{"initial", {{"from_job", parent}}}, {"time", {{"steps", 20}}}});
  const json failed = wait_status(c, broken, {"successful", "failed"}, 60);
  REQUIRE(failed["status"] == "failed");
  const std::string reason = failed["failure"]["reason"];
  CAPTURE(reason);
  CHECK(reason.rfind("initial.from_job: the parent job's checkpoint", 0) == 0);
  CHECK(reason.find(svc.dir().string()) == std::string::npos);
  CHECK(failed["message"].get<std::string>().find(svc.dir().string()) == std::string::npos);
  auto results = c.Get(("/jobs/" + broken + "/results").c_str());
  REQUIRE(results);
  CHECK(results->body.find(svc.dir().string()) == std::string::npos);
  CHECK(healthy_within_1s(c));
}

TEST_CASE("a hard link to the job store in a job folder is neither listed nor served", "[http][limits]") {
  LiveService svc;
  auto c = svc.client();
  const std::string id = submit(c, small_run());
  REQUIRE(wait_status(c, id, {"successful", "failed"}, 60)["status"] == "successful");
  const fs::path job = svc.artifacts().job_dir(id);
  fs::create_hard_link(svc.dir() / "jobs.db", job / "jobs.db");
  fs::create_hard_link(svc.dir() / "jobs.db", job / "copy.csv");
  // even under the name of an output the run wrote
  fs::remove(job / "energy.csv");
  fs::create_hard_link(svc.dir() / "jobs.db", job / "energy.csv");
  std::ofstream(job / "planted.txt") << "not written by the run";
  for (const char* name : {"jobs.db", "copy.csv", "energy.csv", "planted.txt"}) {
    CAPTURE(name);
    auto r = c.Get(("/jobs/" + id + "/outputs/" + name).c_str());
    REQUIRE(r);
    CHECK(r->status == 404);
    CHECK(r->body.find("SQLite format") == std::string::npos);
  }
  const std::string listing = text_of(c, "/jobs/" + id + "/outputs");
  for (const char* name : {"\"jobs.db\"", "\"copy.csv\"", "\"energy.csv\"", "\"planted.txt\""})
    CHECK(listing.find(name) == std::string::npos);
  CHECK(listing.find("\"run.json\"") != std::string::npos);
  auto ok = c.Get(("/jobs/" + id + "/outputs/run.json").c_str());
  REQUIRE(ok);
  CHECK(ok->status == 200);
  CHECK(healthy_within_1s(c));
}

TEST_CASE("SIGTERM during a long deformation phase exits promptly and the job starts over later",
          "[restart][limits]") {
  TempDir dir("sigterm-deform");
  const fs::path data = dir.path() / "data", log = dir.path() / "serve.log";
  std::string id;
  {
    ServerProcess server(data, log);
    auto c = server.client();
    id = submit(c, deforming_run());
    REQUIRE(wait_deforming(c, id, 20, 60)["sim"].value("phase", "") == "deformation");
    const auto t0 = Clock::now();
    CHECK(server.terminate(5) == 0);  // b6b9958: still inside start-up after 15 s
    CHECK(std::chrono::duration<double>(Clock::now() - t0).count() < 5);
  }
  ServerProcess again(data, log);
  auto c = again.client();
  json second;
  REQUIRE(eventually([&] {
    second = json::parse(text_of(c, "/jobs/" + id));
    return second["status"] == "running" && second.value("attempts", 0) == 2;
  }, 30, 100));
  std::ifstream in(data / "jobs" / id / ".job.log");
  std::stringstream ss;
  ss << in.rdbuf();
  CAPTURE(ss.str());
  CHECK(ss.str().find("attempt 2 on") != std::string::npos);
  CHECK(ss.str().find("restarting from step 0 (no checkpoint was written)") != std::string::npos);
  CHECK(healthy_within_1s(c));
  CHECK(again.terminate(5) == 0);
}
