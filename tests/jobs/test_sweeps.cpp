// Sweeps in the jobs layer: JobService::submit_sweep (children checked as submissions of their
// own, problems placed at the sweep document's pointers, one transaction) and the assembler
// (summary.csv, sweep.json, the sheet hook, the sweep's outcome from its children's).
#include "jobs/job_service.h"
#include "jobs/sqlite_job_store.h"
#include "jobs/sweep_assembler.h"
#include "temp_dir.h"

#include <catch2/catch.hpp>

#include <fstream>
#include <sstream>

using namespace sphdrop::jobs;
using sphdrop::testing::TempDir;

namespace {

struct Rig {
  TempDir dir{"sweeps"};
  SqliteJobStore store{dir.path() / "jobs.db"};
  ArtifactStore artifacts{dir.path() / "jobs"};
  Limits limits;
  std::unique_ptr<JobService> service;
  Rig() {
    limits.max_particles = 1000;
    limits.max_particle_steps = 1e6;
    limits.max_sweep_points = 6;
    service = std::make_unique<JobService>(store, artifacts, limits);
  }
  SubmitResponse sweep(json inputs) {
    SubmitRequest r;
    r.inputs = std::move(inputs);
    return service->submit_sweep(r);
  }
  /// Claims the next sph-drop job and ends it as `status`.
  void end_next_child(JobStatus status, const std::string& kind = "") {
    auto c = store.claim(ClaimRequest{"w", 60000, {JobService::kProcessId}});
    REQUIRE(c);
    Outcome o;
    o.status = status;
    o.message = to_string(status);
    if (!kind.empty()) {
      o.failure_kind = kind;
      o.failure_reason = "h collapsed at step 7";
    }
    REQUIRE(store.finish(lease_of(*c), o));
  }
};

std::string detail_at(const SubmitResponse& r, const std::string& pointer) {
  for (const auto& p : r.problems)
    if (p.pointer == pointer) return p.detail;
  return "(none at " + pointer + ")";
}

json small() { return {{"initial", {{"lattice", {8, 8}}}}, {"time", {{"steps", 100}}}}; }

std::string read_text(const std::filesystem::path& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("a sweep stores one ordinary child per point, in point order", "[sweep]") {
  Rig rig;
  const auto r = rig.sweep({{"base", small()}, {"vary", {{"kernel.adke.k", {0.8, 0.9, 1.0}}}}});
  REQUIRE(r.kind == SubmitResponse::Kind::Created);
  const JobRecord& sweep = *r.job;
  CHECK(sweep.process_id == "sph-drop-sweep");
  CHECK(sweep.particles == 3 * 64);
  const auto children = rig.service->sweep_children(sweep);
  REQUIRE(children.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(children[i].process_id == "sph-drop");
    CHECK(children[i].sweep_id == sweep.id);
    CHECK(children[i].status == JobStatus::Accepted);
    CHECK(children[i].config["kernel"]["adke"]["k"] == json({0.8, 0.9, 1.0})[i]);
    CHECK(sweep.config["points"][i]["job"] == children[i].id);
  }
  // not claimable by the assembler before its children are final
  CHECK_FALSE(rig.store.claim(ClaimRequest{"a", 60000, {JobService::kSweepProcessId}}));
}

TEST_CASE("a sweep's problems are placed where they are in the sweep document", "[sweep]") {
  Rig rig;
  // every point over the particle limit: reported once, at the base
  auto r = rig.sweep({{"base", {{"initial", {{"lattice", {40, 40}}}}}}, {"vary", {{"kernel.adke.k", {0.8, 0.9}}}}});
  REQUIRE(r.kind == SubmitResponse::Kind::Invalid);
  REQUIRE(r.problems.size() == 1);
  CHECK(r.problems[0].pointer == "/inputs/base/initial/lattice");
  CHECK(r.problems[0].detail == "1600 particles exceed this service's limit of 1000");
  // one point's own value over the limit: at that value
  r = rig.sweep({{"base", small()}, {"points", {{{"initial.lattice", {8, 8}}}, {{"initial.lattice", {50, 50}}}}}});
  REQUIRE(r.problems.size() == 1);
  CHECK(r.problems[0].pointer == "/inputs/points/1/initial.lattice");
  // the cost limit depends on the point: at the base, naming the point
  r = rig.sweep({{"base", {{"initial", {{"lattice", {30, 30}}}}, {"time", {{"steps", 1000}}}}},
                 {"vary", {{"kernel.adke.k", {0.8}}, {"initial.spacing", {0.7}}}},
                 {"points", {{{"time.steps", 100}}, {{"time.steps", 5000}}}}});
  REQUIRE(r.problems.size() == 1);
  CHECK(r.problems[0].pointer == "/inputs/points/1/time.steps");
  // the service's own refusals (from_checkpoint) and the point limit
  r = rig.sweep({{"base", small()}, {"points", {{{"initial.from_checkpoint", "/etc/passwd"}}}}});
  CHECK(detail_at(r, "/inputs/points/0/initial.from_checkpoint") ==
        "not accepted by the service; use initial.from_job with a jobID");
  r = rig.sweep({{"base", small()}, {"vary", {{"kernel.adke.k", {0.5, 0.6, 0.7, 0.8}}, {"fluid.b", {0.4, 0.5}}}}});
  CHECK(detail_at(r, "/inputs") == "8 points exceed the limit of 6");
  // nothing stored by a refused sweep
  ListQuery all(Viewer::all());
  CHECK(rig.store.list(all).jobs.empty());
}

TEST_CASE("the assembler writes the summary and finishes the sweep from its children", "[sweep]") {
  Rig rig;
  const auto r = rig.sweep({{"base", small()}, {"vary", {{"fluid.shear_viscosity", {0.5, 1, 2}}}}});
  REQUIRE(r.kind == SubmitResponse::Kind::Created);
  const auto children = rig.service->sweep_children(*r.job);
  // the children's run folders as the workers leave them
  for (const auto& c : children) {
    std::filesystem::create_directories(rig.artifacts.job_dir(c.id));
    std::ofstream(rig.artifacts.job_dir(c.id) / "run.json")
        << json{{"status", "successful"}, {"config", c.config}, {"summary", {{"radius", 12.5}}}}.dump();
  }
  rig.end_next_child(JobStatus::Successful);
  rig.end_next_child(JobStatus::Failed, "numerical");
  CHECK_FALSE(rig.store.claim(ClaimRequest{"a", 60000, {JobService::kSweepProcessId}}));  // one left
  rig.end_next_child(JobStatus::Successful);

  std::vector<std::string> analysed;
  std::vector<std::filesystem::path> drawn;
  SweepHooks hooks;
  hooks.analyze = [&](const std::filesystem::path& d) {
    analysed.push_back(d.filename().string());
    std::ofstream(d / "analysis.json") << R"({"history": {"ke_max": 2.5}})";
    return std::string();
  };
  hooks.draw_sheet = [&](const sphdrop::sweep::SweepPlan& plan, const std::vector<std::filesystem::path>& runs,
                         const std::filesystem::path& out) {
    CHECK(plan.points.size() == 3);
    CHECK(plan.points[2].config["fluid"]["shear_viscosity"] == 2.0);
    drawn = runs;
    std::ofstream(out) << "png";
  };
  SweepAssembler assembler(rig.store, rig.artifacts, hooks);
  auto claimed = rig.store.claim(ClaimRequest{"a", 60000, {JobService::kSweepProcessId}});
  REQUIRE(claimed);
  assembler.assemble(*claimed);

  const auto done = rig.store.get(r.job->id, Viewer::all());
  REQUIRE(done);
  CHECK(done->status == JobStatus::Successful);
  CHECK(done->message == "3 points: 2 successful, 1 failed, 0 dismissed");
  CHECK(analysed == std::vector<std::string>{children[0].id, children[2].id});  // successful ones
  CHECK(drawn.size() == 3);
  const auto dir = rig.artifacts.job_dir(r.job->id);
  const std::string csv = read_text(dir / "summary.csv");
  CHECK(csv.find("p01," + children[0].id + ",0.5,successful,") != std::string::npos);
  CHECK(csv.find("p02," + children[1].id + ",1,failed,") != std::string::npos);
  CHECK(csv.find("h collapsed at step 7") != std::string::npos);
  CHECK(csv.find(",2.5,") != std::string::npos);  // ke_max of an analysed point
  CHECK(std::filesystem::exists(dir / "sweep.json"));
  CHECK(std::filesystem::exists(dir / "sheet.png"));
}

TEST_CASE("a sweep whose points all failed fails with their kind", "[sweep]") {
  Rig rig;
  const auto r = rig.sweep({{"base", small()}, {"vary", {{"kernel.adke.k", {0.8, 0.9}}}}});
  REQUIRE(r.kind == SubmitResponse::Kind::Created);
  rig.end_next_child(JobStatus::Failed, "numerical");
  rig.end_next_child(JobStatus::Failed, "numerical");
  SweepAssembler assembler(rig.store, rig.artifacts, SweepHooks{});
  auto claimed = rig.store.claim(ClaimRequest{"a", 60000, {JobService::kSweepProcessId}});
  REQUIRE(claimed);
  assembler.assemble(*claimed);
  const auto done = rig.store.get(r.job->id, Viewer::all());
  CHECK(done->status == JobStatus::Failed);
  CHECK(done->failure_kind == "numerical");
  CHECK(done->failure_reason.value_or("").rfind("no point succeeded; p01: h collapsed at step 7", 0) == 0);
}

TEST_CASE("cancelling a sweep dismisses its waiting children at once", "[sweep]") {
  Rig rig;
  const auto r = rig.sweep({{"base", small()}, {"vary", {{"kernel.adke.k", {0.8, 0.9}}}}});
  REQUIRE(r.kind == SubmitResponse::Kind::Created);
  const auto after = rig.service->cancel(r.job->id, sphdrop::jobs::Viewer::all());
  REQUIRE(after);
  CHECK(after->status == JobStatus::Dismissed);
  for (const auto& c : rig.service->sweep_children(*r.job)) CHECK(c.status == JobStatus::Dismissed);
}
