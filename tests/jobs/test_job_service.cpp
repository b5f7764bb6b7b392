// JobService: submission rules (schema problems with pointers, limits, chaining, tags, keys).
#include "jobs/job_service.h"
#include "jobs/sqlite_job_store.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>

#include <array>
#include <fstream>
#include <limits>
#include <set>

using namespace sphdrop;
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
  // the stored configuration names the parent by its ID, never by a server path (#11)
  CHECK(child.job->config["initial"]["from_job"] == parent.job->id);
  CHECK(child.job->config["initial"]["from_checkpoint"].is_null());
  CHECK(child.job->config.dump().find(rig.dir.path().string()) == std::string::npos);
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

namespace {

const config::Problem* problem_at(const SubmitResponse& r, const std::string& ptr) {
  for (const auto& p : r.problems)
    if (p.pointer == ptr) return &p;
  return nullptr;
}

}  // namespace

TEST_CASE("job IDs: 128 bits from the CSPRNG, 32 hex digits, never repeated", "[service][ids]") {
  std::set<std::string> ids;
  std::array<std::set<char>, 32> digits_seen;
  for (int i = 0; i < 2000; ++i) {
    const std::string id = new_job_id();
    REQUIRE(id.size() == 32);
    REQUIRE(is_job_id(id));
    ids.insert(id);
    for (int k = 0; k < 32; ++k) digits_seen[k].insert(id[k]);
  }
  CHECK(ids.size() == 2000);
  // every one of the 32 positions takes (nearly) all 16 digits over 2000 IDs: no fixed half
  for (int k = 0; k < 32; ++k) CHECK(digits_seen[k].size() >= 14);
  Rig rig;
  auto r = rig.submit(small());
  REQUIRE(r.kind == SubmitResponse::Kind::Created);
  CHECK(r.job->id.size() == 32);
  CHECK(is_job_id("0123456789abcdef"));  // IDs stored before 128-bit IDs still resolve
  CHECK_FALSE(is_job_id("0123456789abcdef0"));
  CHECK_FALSE(is_job_id("0123456789ABCDEF0123456789ABCDEF"));
}

TEST_CASE("every step of every phase counts against the particle-step limit", "[service][limits]") {
  Rig rig;  // limits: 1000 particles, 1e6 particle-steps
  // the reproduction: 10^4 increments x 10^5 relaxation steps, one time step
  auto huge = rig.submit({{"initial", {{"lattice", {10, 10}}, {"aspect_ratio", 3.0},
                                       {"deformation", "incremental"}, {"deformation_increments", 10000},
                                       {"deformation_relax_steps", 100000}}},
                          {"time", {{"steps", 1}}}});
  REQUIRE(huge.kind == SubmitResponse::Kind::Invalid);
  const auto* p = problem_at(huge, "/inputs/initial/deformation_relax_steps");
  REQUIRE(p);
  CHECK(p->detail.find("1000000000 deformation + 1 run") != std::string::npos);
  CHECK(p->detail.find("max_particle_steps") != std::string::npos);
  CHECK(p->detail.find("1e+06") != std::string::npos);  // the limit itself

  auto impulse = rig.submit({{"initial", {{"lattice", {10, 10}}, {"aspect_ratio", 2.0},
                                          {"deformation", "impulse"}}},
                             {"time", {{"steps", 1}}}});
  REQUIRE(impulse.kind == SubmitResponse::Kind::Invalid);
  CHECK(problem_at(impulse, "/inputs/initial/deformation"));

  // just under the limit with both phases: 100 x (5000 + 4999) < 1e6; one more run step is over
  json fits = {{"initial", {{"lattice", {10, 10}}, {"aspect_ratio", 2.0}, {"deformation", "incremental"},
                            {"deformation_increments", 50}, {"deformation_relax_steps", 100}}},
               {"time", {{"steps", 5000}}}};
  CHECK(rig.submit(fits).kind == SubmitResponse::Kind::Created);
  fits["time"]["steps"] = 5001;
  auto over = rig.submit(fits);
  REQUIRE(over.kind == SubmitResponse::Kind::Invalid);
  CHECK(problem_at(over, "/inputs/time/steps"));
  // without elongation the deformation settings cost nothing
  fits["initial"]["aspect_ratio"] = 1.0;
  fits["time"]["steps"] = 9000;
  CHECK(rig.submit(fits).kind == SubmitResponse::Kind::Created);
}

TEST_CASE("output bytes and render cost are estimated and refused over the limits", "[service][limits]") {
  Rig rig;
  rig.limits.max_particle_steps = 1e12;
  rig.limits.max_job_bytes = 1e9;
  rig.service = std::make_unique<JobService>(rig.store, rig.artifacts, rig.limits);
  // the 263 MB in 7.7 s: every step a snapshot and a kept checkpoint
  auto disk = rig.submit({{"initial", {{"lattice", {30, 30}}}}, {"time", {{"steps", 100000}}},
                          {"output", {{"snapshot_every", 1}, {"checkpoint_every", 1}, {"keep_checkpoints", true}}}});
  REQUIRE(disk.kind == SubmitResponse::Kind::Invalid);
  const auto* p = problem_at(disk, "/inputs/output/snapshot_every");
  REQUIRE(p);
  CHECK(p->detail.find("max_job_bytes") != std::string::npos);
  CAPTURE(p->detail);
  CHECK(p->detail.find("limit of 954 MiB") != std::string::npos);  // the limit, 1e9 bytes

  auto kept = rig.submit({{"initial", {{"lattice", {30, 30}}}}, {"time", {{"steps", 100000}}},
                          {"output", {{"checkpoint_every", 1}, {"keep_checkpoints", true}}}});
  REQUIRE(kept.kind == SubmitResponse::Kind::Invalid);
  CHECK(problem_at(kept, "/inputs/output/keep_checkpoints"));

  auto canvas = rig.submit({{"initial", {{"lattice", {30, 30}}}}, {"time", {{"steps", 1}}},
                            {"output", {{"frame", {{"width", 8192}, {"height", 8192}}}}}});
  REQUIRE(canvas.kind == SubmitResponse::Kind::Invalid);
  p = problem_at(canvas, "/inputs/output/frame/width");
  REQUIRE(p);
  CHECK(p->detail.find("max_frame_pixels") != std::string::npos);

  auto discs = rig.submit({{"initial", {{"lattice", {30, 30}}}}, {"time", {{"steps", 1}}},
                           {"output", {{"frame", {{"width", 2048}, {"height", 2048}, {"particle_radius", 20}}}}}});
  REQUIRE(discs.kind == SubmitResponse::Kind::Invalid);
  p = problem_at(discs, "/inputs/output/frame/particle_radius");
  REQUIRE(p);
  CHECK(p->detail.find("max_frame_paint") != std::string::npos);

  auto many = rig.submit({{"initial", {{"lattice", {30, 30}}}}, {"time", {{"steps", 1000000}}},
                          {"output", {{"frame_every", 1}, {"snapshot_every", 0}}}});
  REQUIRE(many.kind == SubmitResponse::Kind::Invalid);
  p = problem_at(many, "/inputs/output/frame_every");
  REQUIRE(p);
  CHECK((p->detail.find("max_render_pixels") != std::string::npos ||
         p->detail.find("max_job_bytes") != std::string::npos));

  // the defaults of a paper run pass
  CHECK(rig.submit({{"initial", {{"lattice", {30, 30}}}}}).kind == SubmitResponse::Kind::Created);
  // no frames: no render cost, however large the frame settings
  CHECK(rig.submit({{"initial", {{"lattice", {30, 30}}}}, {"time", {{"steps", 1}}},
                    {"output", {{"frames", false}, {"frame", {{"width", 8192}, {"height", 8192}}}}}})
            .kind == SubmitResponse::Kind::Created);
}

TEST_CASE("from_job of another dimension is refused at submission", "[service]") {
  Rig rig;
  auto parent = rig.submit(small());
  REQUIRE(parent.kind == SubmitResponse::Kind::Created);
  auto c = rig.store.claim(ClaimRequest{"w", 60000, {}});
  Outcome o;
  o.status = JobStatus::Successful;
  REQUIRE(rig.store.finish(lease_of(*c), o));
  std::filesystem::create_directories(rig.artifacts.job_dir(parent.job->id));
  std::ofstream(rig.artifacts.job_dir(parent.job->id) / "checkpoint.bin") << "x";

  auto three = rig.submit({{"dimension", 3}, {"initial", {{"from_job", parent.job->id}, {"lattice", {4, 4, 4}}}},
                           {"time", {{"steps", 10}}}});
  REQUIRE(three.kind == SubmitResponse::Kind::Invalid);
  const auto* p = problem_at(three, "/inputs/dimension");
  REQUIRE(p);
  CHECK(p->detail.find("2-D") != std::string::npos);
  CHECK(rig.submit({{"initial", {{"from_job", parent.job->id}}}, {"time", {{"steps", 10}}}}).kind ==
        SubmitResponse::Kind::Created);
}

TEST_CASE("a disk with less than min_free_bytes free: submissions are refused as storage", "[service][limits]") {
  Rig rig;
  rig.limits.min_free_bytes = std::numeric_limits<std::uintmax_t>::max();
  rig.service = std::make_unique<JobService>(rig.store, rig.artifacts, rig.limits);
  auto r = rig.submit(small());
  REQUIRE(r.kind == SubmitResponse::Kind::InsufficientStorage);
  REQUIRE(r.problems.size() == 1);
  CHECK(r.problems[0].detail.find("min_free_bytes") != std::string::npos);
  CHECK(rig.store.list(ListQuery{Viewer::all()}).jobs.empty());
  // invalid input is still reported as such
  CHECK(rig.submit({{"time", {{"steps", -1}}}}).kind == SubmitResponse::Kind::Invalid);
}

TEST_CASE("tags with control characters are refused at their pointer", "[service]") {
  Rig rig;
  // U+0000 is what PostgreSQL's jsonb cannot store; newlines would forge log lines
  auto nul = rig.submit(small(), {{"study", std::string("a\0b", 3)}});
  CHECK(nul.kind == SubmitResponse::Kind::Invalid);
  CHECK(has_pointer(nul, "/tags/study"));
  auto newline = rig.submit(small(), {{"x\ny", "fine"}});
  CHECK(newline.kind == SubmitResponse::Kind::Invalid);
  CHECK(has_pointer(newline, "/tags/x\ny"));
  CHECK(rig.submit(small(), {{"study", "T = 0.2, \u03b7 = 1"}}).kind == SubmitResponse::Kind::Created);
}
