// JobService: submission rules (schema problems with pointers, limits, chaining, tags, keys).
#include "jobs/job_service.h"
#include "jobs/sqlite_job_store.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>

#include <fstream>

using namespace sphdrop::jobs;
using sphdrop::testing::TempDir;

namespace {

struct Rig {
  TempDir dir{"service"};
  SqliteJobStore store{dir.path() / "jobs.db"};
  ArtifactStore artifacts{dir.path() / "jobs"};
  Limits limits;
  std::unique_ptr<JobService> service;
  Rig() {
    limits.max_particles = 1000;
    limits.max_particle_steps = 1e6;
    service = std::make_unique<JobService>(store, artifacts, limits);
  }
  SubmitResponse submit(json inputs, json tags = nullptr) {
    SubmitRequest r;
    r.inputs = std::move(inputs);
    r.tags = std::move(tags);
    return service->submit(r);
  }
};

bool has_pointer(const SubmitResponse& r, const std::string& ptr) {
  for (const auto& p : r.problems)
    if (p.pointer == ptr) return true;
  return false;
}

json small() { return {{"initial", {{"lattice", {8, 8}}}}, {"time", {{"steps", 100}}}}; }

}  // namespace

TEST_CASE("a valid submission is stored normalised and wakes the workers", "[service]") {
  Rig rig;
  int woken = 0;
  rig.service->set_on_submitted([&] { ++woken; });
  auto r = rig.submit(small(), {{"study", "T0.2"}});
  REQUIRE(r.kind == SubmitResponse::Kind::Created);
  CHECK(woken == 1);
  CHECK(is_job_id(r.job->id));
  CHECK(r.job->particles == 64);
  CHECK(r.job->steps == 100);
  CHECK(r.job->tags["study"] == "T0.2");
  CHECK(r.job->config["fluid"]["a"] == 2.0);  // defaults filled in
  CHECK(r.job->request["inputs"]["initial"]["lattice"] == json({8, 8}));
}

TEST_CASE("every problem is reported at once with JSON pointers", "[service]") {
  Rig rig;
  json bad = {{"initial", {{"lattice", {8, "x"}}, {"colour", "red"}}},
              {"kernel", {{"adke", {{"k", -1}}}}},
              {"fluid", {{"shear_viscosity", -2.0}}},
              {"time", {{"dt", "fast"}}}};
  auto r = rig.submit(bad, {{"ok", "yes"}, {"n", 5}});
  REQUIRE(r.kind == SubmitResponse::Kind::Invalid);
  CHECK(has_pointer(r, "/inputs/initial/lattice/1"));
  CHECK(has_pointer(r, "/inputs/initial/colour"));
  CHECK(has_pointer(r, "/inputs/kernel/adke/k"));
  CHECK(has_pointer(r, "/inputs/fluid/shear_viscosity"));
  CHECK(has_pointer(r, "/inputs/time/dt"));
  CHECK(has_pointer(r, "/tags/n"));
  CHECK(rig.store.list(ListQuery{Viewer::all()}).jobs.empty());

  auto missing = rig.submit(nullptr);
  REQUIRE(missing.kind == SubmitResponse::Kind::Invalid);
  CHECK(has_pointer(missing, "/inputs"));
}

TEST_CASE("limits on particles and particles x steps are input problems", "[service]") {
  Rig rig;
  auto many = rig.submit({{"initial", {{"lattice", {40, 40}}}}, {"time", {{"steps", 1}}}});
  REQUIRE(many.kind == SubmitResponse::Kind::Invalid);
  CHECK(has_pointer(many, "/inputs/initial/lattice"));
  auto costly = rig.submit({{"initial", {{"lattice", {20, 20}}}}, {"time", {{"steps", 5000}}}});
  REQUIRE(costly.kind == SubmitResponse::Kind::Invalid);
  CHECK(has_pointer(costly, "/inputs/time/steps"));
  // reported together with unrelated problems
  auto both = rig.submit({{"initial", {{"lattice", {40, 40}}}}, {"kernel", {{"dilation", 0}}}});
  CHECK(has_pointer(both, "/inputs/initial/lattice"));
  CHECK(has_pointer(both, "/inputs/kernel/dilation"));
}

TEST_CASE("server-side paths are refused, from_job must name a successful job", "[service]") {
  Rig rig;
  auto path = rig.submit({{"initial", {{"from_checkpoint", "/etc/passwd"}}}});
  REQUIRE(path.kind == SubmitResponse::Kind::Invalid);
  CHECK(has_pointer(path, "/inputs/initial/from_checkpoint"));

  auto unknown = rig.submit({{"initial", {{"from_job", "0123456789abcdef"}}}});
  REQUIRE(unknown.kind == SubmitResponse::Kind::Invalid);
  CHECK(has_pointer(unknown, "/inputs/initial/from_job"));

  auto parent = rig.submit(small());
  REQUIRE(parent.kind == SubmitResponse::Kind::Created);
  auto not_done = rig.submit({{"initial", {{"from_job", parent.job->id}}}, {"time", {{"steps", 10}}}});
  REQUIRE(not_done.kind == SubmitResponse::Kind::Invalid);
  CHECK(not_done.problems[0].detail.find("accepted") != std::string::npos);

  // make the parent successful with a checkpoint
  auto c = rig.store.claim(ClaimRequest{"w", 60000, {}});
  Outcome o;
  o.status = JobStatus::Successful;
  REQUIRE(rig.store.finish(lease_of(*c), o));
  auto no_file = rig.submit({{"initial", {{"from_job", parent.job->id}}}, {"time", {{"steps", 10}}}});
  CHECK(no_file.kind == SubmitResponse::Kind::Invalid);
  std::filesystem::create_directories(rig.artifacts.job_dir(parent.job->id));
  std::ofstream(rig.artifacts.job_dir(parent.job->id) / "checkpoint.bin") << "x";

  auto child = rig.submit({{"initial", {{"from_job", parent.job->id}}}, {"time", {{"steps", 10}}}});
  REQUIRE(child.kind == SubmitResponse::Kind::Created);
  CHECK(child.job->parent_id == parent.job->id);
  CHECK(child.job->particles == 64);  // from the parent
  CHECK(child.job->config["initial"]["from_job"].is_null());
  const std::string cp = child.job->config["initial"]["from_checkpoint"];
  CHECK(cp == std::filesystem::absolute(rig.artifacts.job_dir(parent.job->id) / "checkpoint.bin").string());
  CHECK(child.job->request["inputs"]["initial"]["from_job"] == parent.job->id);
}

TEST_CASE("idempotency keys replay the same job and refuse a different body", "[service]") {
  Rig rig;
  SubmitRequest r;
  r.inputs = small();
  r.idempotency_key = "abc";
  auto first = rig.service->submit(r);
  REQUIRE(first.kind == SubmitResponse::Kind::Created);
  auto replay = rig.service->submit(r);
  REQUIRE(replay.kind == SubmitResponse::Kind::Replayed);
  CHECK(replay.job->id == first.job->id);
  // equivalent bodies (1e2 for 100) normalise to the same request
  r.inputs["time"]["steps"] = 100.0;
  CHECK(rig.service->submit(r).kind == SubmitResponse::Kind::Replayed);
  r.inputs["time"]["steps"] = 50;
  CHECK(rig.service->submit(r).kind == SubmitResponse::Kind::KeyConflict);
  CHECK(rig.store.list(ListQuery{Viewer::all()}).jobs.size() == 1);
}

TEST_CASE("artifact names: traversal and hidden files are refused", "[artifacts]") {
  Rig rig;
  const std::string id = "0123456789abcdef";
  std::filesystem::create_directories(rig.artifacts.job_dir(id) / "particles");
  std::ofstream(rig.artifacts.job_dir(id) / "energy.csv") << "step\n0\n";
  std::ofstream(rig.artifacts.job_dir(id) / "particles" / "particles_00000100.vtp") << "<VTKFile/>";
  std::ofstream(rig.artifacts.job_dir(id) / "run.json.tmp") << "{";
  std::ofstream(rig.dir.path() / "secret.txt") << "no";
  std::filesystem::create_symlink(rig.dir.path() / "secret.txt", rig.artifacts.job_dir(id) / "link.txt");

  std::filesystem::path out;
  using L = ArtifactStore::Lookup;
  CHECK(rig.artifacts.resolve(id, "energy.csv", out) == L::Found);
  CHECK(rig.artifacts.resolve(id, "particles/particles_00000100.vtp", out) == L::Found);
  for (const char* bad : {"../secret.txt", "particles/../../secret.txt", "/etc/passwd", "./energy.csv",
                          "particles//particles_00000100.vtp", ".hidden", "a\\b", ""})
    CHECK(rig.artifacts.resolve(id, bad, out) == L::InvalidName);
  CHECK(rig.artifacts.resolve(id, "link.txt", out) == L::NotFound);
  CHECK(rig.artifacts.resolve(id, "particles", out) == L::NotFound);
  CHECK(rig.artifacts.resolve(id, "run.json.tmp", out) == L::NotFound);
  CHECK(rig.artifacts.resolve("../../etc", "passwd", out) == L::NotFound);

  auto list = rig.artifacts.list(id);
  REQUIRE(list.size() == 2);
  CHECK(list[0].name == "energy.csv");
  CHECK(list[0].kind == "energy");
  CHECK(list[0].media_type == "text/csv");
  CHECK(list[1].kind == "snapshot");
  CHECK(list[1].step == 100);
  CHECK(list[1].media_type == "application/xml");
}
