// The run driver end to end: outputs, failures as results, presets.
#include "core/config/run_config.h"
#include "core/deformation.h"
#include "core/diagnostics.h"
#include "core/io/vtp.h"
#include "core/run/output_manifest.h"
#include "core/run/run_driver.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

using namespace sphdrop;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sphdrop-test-" + name);
  fs::remove_all(dir);
  return dir;
}

config::json small_config(int steps) {
  return {{"initial", {{"lattice", {10, 10}}}},
          {"kernel", {{"adke", {{"k", 0.9}, {"sensitivity", 0.6}}}}},
          {"time", {{"steps", steps}}},
          {"output",
           {{"energy_every", 10}, {"snapshot_every", 50}, {"frame_every", 0},
            {"checkpoint_every", 50}}}};
}

std::vector<std::string> lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

TEST_CASE("a run writes run.json, energy.csv, snapshots and a checkpoint", "[run]") {
  const fs::path dir = fresh_dir("outputs");
  const RunResult r = run_simulation(RunConfig::from_json(small_config(100)), dir, {});
  REQUIRE(r.status == RunStatus::Completed);
  CHECK(r.steps_done == 100);
  CHECK(fs::exists(dir / "checkpoint.bin"));
  const auto csv = lines(dir / "energy.csv");
  REQUIRE(csv.size() == 1 + 11);  // header + steps 0, 10, ..., 100
  CHECK(csv[0].rfind("step,time,e_kinetic,e_thermal,e_cohesive,e_total,momentum_x,momentum_y", 0) == 0);
  const auto pvd = io::read_pvd(dir / "particles.pvd");
  REQUIRE(pvd.size() == 3);  // steps 0, 50, 100
  CHECK(pvd.back().time == Approx(0.5));
  const io::Snapshot s = io::read_vtp(dir / pvd.back().file);
  CHECK(s.step == 100);
  CHECK(s.points.size() == 3 * 100);
  std::vector<std::string> names;
  for (const auto& a : s.arrays) names.push_back(a.name);
  for (const char* want : {"density", "pilot_density", "cohesive_density", "smoothing_length",
                           "velocity", "temperature", "internal_energy", "pressure", "mass", "id"})
    CHECK(std::find(names.begin(), names.end(), want) != names.end());
  const auto run = config::read_json_file((dir / "run.json").string());
  CHECK(run["status"] == "successful");
  // one energy vocabulary: the energy.csv columns, run.json's definitions and summary
  for (const EnergyTerm& e : energy_terms()) {
    CAPTURE(e.name);
    CHECK(csv[0].find(std::string(",") + e.name + ",") != std::string::npos);
    CHECK(run["definitions"].contains(e.name));
    CHECK(run["summary"][e.name].is_number());
  }
  CHECK(run["config"]["time"]["steps"] == 100);
  CHECK(run["summary"]["step"] == 100);
}

TEST_CASE("the frame sink's notes reach the result and run.json", "[run]") {
  struct NotingSink : FrameSink {
    int frames = 0;
    bool finished = false;
    void frame(const FrameData&, const fs::path&) override { ++frames; }
    void finish(const fs::path&) override { finished = true; }
    std::vector<std::string> notes() const override {
      return finished ? std::vector<std::string>{"no movie: testing"} : std::vector<std::string>{};
    }
  } sink;
  RunHooks hooks;
  hooks.frames = &sink;
  const fs::path dir = fresh_dir("notes");
  const RunResult r = run_simulation(RunConfig::from_json(small_config(20)), dir, hooks);
  REQUIRE(r.status == RunStatus::Completed);
  CHECK(sink.finished);
  CHECK(sink.frames == 2);  // first and last (frame_every 0)
  CHECK(r.notes == std::vector<std::string>{"no movie: testing"});
  const auto run = config::read_json_file((dir / "run.json").string());
  CHECK(run["notes"] == config::json::array({"no movie: testing"}));
}

TEST_CASE("a blow-up ends the run as failed/numerical, not a crash", "[run]") {
  auto cfg = small_config(200);
  cfg["time"]["dt"] = 2.0;
  const fs::path dir = fresh_dir("blowup");
  const RunResult r = run_simulation(RunConfig::from_json(cfg), dir, {});
  CHECK(r.status == RunStatus::Failed);
  CHECK(r.failure_kind == FailureKind::Numerical);
  CHECK(r.message.find("particle") != std::string::npos);
  CHECK(config::read_json_file((dir / "run.json").string())["failure"]["kind"] == "numerical");
}

TEST_CASE("a missing checkpoint is an input failure naming the key", "[run]") {
  auto cfg = small_config(10);
  cfg["initial"]["from_checkpoint"] = "/nonexistent/checkpoint.bin";
  const RunResult r = run_simulation(RunConfig::from_json(cfg), fresh_dir("nockpt"), {});
  CHECK(r.status == RunStatus::Failed);
  CHECK(r.failure_kind == FailureKind::Input);
  CHECK(r.message.find("initial.from_checkpoint") != std::string::npos);
}

TEST_CASE("should_stop stops the run and leaves a resumable checkpoint", "[run]") {
  const fs::path dir = fresh_dir("stop");
  RunHooks hooks;
  long calls = 0;
  hooks.should_stop = [&] { return ++calls > 30; };
  const RunResult r = run_simulation(RunConfig::from_json(small_config(100)), dir, hooks);
  CHECK(r.status == RunStatus::Stopped);
  CHECK(r.steps_done == 30);
  RunHooks resume;
  resume.resume = true;
  const RunResult r2 = run_simulation(RunConfig::from_json(small_config(100)), dir, resume);
  CHECK(r2.status == RunStatus::Completed);
  CHECK(r2.steps_done == 100);
  CHECK(lines(dir / "energy.csv").size() == 1 + 11);  // no duplicated rows after the resume
}

TEST_CASE("every shipped preset is a valid configuration", "[run][presets]") {
  int found = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(SPHDROP_SOURCE_DIR) / "examples")) {
    if (entry.path().extension() != ".json") continue;
    const std::string stem = entry.path().stem().string();
    if (stem.size() > 6 && stem.compare(stem.size() - 6, 6, "-sweep") == 0) continue;  // tests/sweep
    CAPTURE(entry.path().string());
    CHECK_NOTHROW(RunConfig::from_json(config::read_json_file(entry.path().string())));
    ++found;
  }
  CHECK(found >= 6);
}

namespace {

config::json deforming_config(const std::string& method) {
  auto cfg = small_config(100);
  cfg["initial"]["aspect_ratio"] = 1.5;
  cfg["initial"]["deformation"] = method;
  cfg["initial"]["deformation_increments"] = 20;
  cfg["initial"]["deformation_relax_steps"] = 50;
  return cfg;
}

/// Records every progress report.
struct ProgressLog {
  std::vector<Progress> reports;
  void attach(RunHooks& hooks) {
    hooks.on_progress = [this](const Progress& p) { reports.push_back(p); };
  }
  long in_phase(RunPhase phase) const {
    return std::count_if(reports.begin(), reports.end(), [&](const Progress& p) { return p.phase == phase; });
  }
};

}  // namespace

TEST_CASE("an incremental deformation reports every step and stops when asked, without a checkpoint",
          "[run][limits]") {
  const fs::path dir = fresh_dir("deform-stop");
  RunHooks hooks;
  ProgressLog log;
  log.attach(hooks);
  long calls = 0;
  hooks.should_stop = [&] { return ++calls > 100; };
  const RunResult r = run_simulation(RunConfig::from_json(deforming_config("incremental")), dir, hooks);
  REQUIRE(r.status == RunStatus::Stopped);
  CHECK(calls == 101);  // asked after every one of the 1000 relaxation steps, not only in the run
  CHECK(r.steps_done == 0);
  CHECK(r.message.find("deformation phase at step 101 of 1000") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "checkpoint.bin"));  // a half-deformed drop is no resume point
  REQUIRE(log.in_phase(RunPhase::Deformation) == 101);
  const Progress& last = log.reports.back();
  CHECK(last.phase_step == 101);
  CHECK(last.phase_steps == 1000);
  CHECK(last.work_done == 101);
  CHECK(last.work_total == 1100);
}

TEST_CASE("an impulse release asks should_stop after every step of its search", "[run][limits]") {
  const fs::path dir = fresh_dir("impulse-stop");
  RunHooks hooks;
  ProgressLog log;
  log.attach(hooks);
  long calls = 0;
  hooks.should_stop = [&] { return ++calls > 250; };
  const RunResult r = run_simulation(RunConfig::from_json(deforming_config("impulse")), dir, hooks);
  REQUIRE(r.status == RunStatus::Stopped);
  CHECK(calls == 251);
  CHECK(r.message.find("deformation phase") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "checkpoint.bin"));
  REQUIRE_FALSE(log.reports.empty());
  CHECK(log.reports.back().phase == RunPhase::Deformation);
  CHECK(log.reports.back().phase_steps == kImpulseMaxSteps);
}

TEST_CASE("progress counts the steps of both phases, in order, up to their total", "[run][limits]") {
  const fs::path dir = fresh_dir("deform-progress");
  RunHooks hooks;
  ProgressLog log;
  log.attach(hooks);
  long calls = 0;
  hooks.should_stop = [&] { return ++calls < 0; };
  const RunResult r = run_simulation(RunConfig::from_json(deforming_config("incremental")), dir, hooks);
  REQUIRE(r.status == RunStatus::Completed);
  CHECK(calls == 1000 + 100);
  CHECK(log.in_phase(RunPhase::Deformation) == 1000);
  CHECK(log.in_phase(RunPhase::Run) >= 100);
  long previous = -1;
  bool ordered = true, phases_in_order = true;
  RunPhase phase = RunPhase::Deformation;
  for (const auto& p : log.reports) {
    ordered = ordered && p.work_done >= previous && p.work_total == 1100;
    phases_in_order = phases_in_order && !(phase == RunPhase::Run && p.phase == RunPhase::Deformation);
    previous = p.work_done;
    phase = p.phase;
  }
  CHECK(ordered);
  CHECK(phases_in_order);
  CHECK(log.reports.back().work_done == 1100);
  CHECK(log.reports.back().step == 100);
}

TEST_CASE("an output that cannot be written is a resource failure named relative to the run",
          "[run][limits]") {
  const fs::path dir = fresh_dir("unwritable");
  fs::create_directories(dir / "particles" / "particles_00000050.vtp.tmp");  // blocks the write
  const RunResult r = run_simulation(RunConfig::from_json(small_config(100)), dir, {});
  REQUIRE(r.status == RunStatus::Failed);
  CHECK(r.failure_kind == FailureKind::Resource);
  CHECK(r.message.rfind("particles/particles_00000050.vtp cannot be written", 0) == 0);
  CHECK(r.message.find(dir.string()) == std::string::npos);
  CHECK(config::read_json_file((dir / "run.json").string())["failure"]["kind"] == "resource");
}

TEST_CASE("a chained run names its start as initial.from_job, never by its path", "[run][limits]") {
  auto cfg = small_config(10);
  cfg["initial"]["from_job"] = "0123456789abcdef0123456789abcdef";
  const fs::path dir = fresh_dir("chained");
  const RunResult outside = run_simulation(RunConfig::from_json(cfg), dir, {});
  CHECK(outside.status == RunStatus::Failed);
  CHECK(outside.failure_kind == FailureKind::Input);
  CHECK(outside.message.find("initial.from_job") != std::string::npos);

  RunHooks hooks;
  hooks.start_checkpoint = "/srv/secret-data/jobs/0123456789abcdef0123456789abcdef/checkpoint.bin";
  const RunResult r = run_simulation(RunConfig::from_json(cfg), dir, hooks);
  REQUIRE(r.status == RunStatus::Failed);
  CHECK(r.failure_kind == FailureKind::Input);
  CHECK(r.message.rfind("initial.from_job: the parent job's checkpoint", 0) == 0);
  CHECK(r.message.find("/srv") == std::string::npos);
  const std::string run_json = config::read_json_file((dir / "run.json").string()).dump();
  CHECK(run_json.find("/srv") == std::string::npos);
}

TEST_CASE("the output manifest lists what the run wrote, and nothing else", "[run][limits]") {
  const fs::path dir = fresh_dir("manifest");
  fs::create_directories(dir);
  std::ofstream(dir / "planted.txt") << "not written by the run";
  const RunResult r = run_simulation(RunConfig::from_json(small_config(100)), dir, {});
  REQUIRE(r.status == RunStatus::Completed);
  const auto names = OutputManifest::read(dir);
  const std::set<std::string> want = {"run.json", "energy.csv", "particles.pvd", "checkpoint.bin",
                                      "particles/particles_00000000.vtp",
                                      "particles/particles_00000050.vtp",
                                      "particles/particles_00000100.vtp"};
  CHECK(names == want);
  for (const auto& n : names) CHECK(fs::is_regular_file(dir / n));
}

TEST_CASE("hide_path removes a folder from messages, absolute or as given", "[run][limits]") {
  CHECK(hide_path("/data/jobs/ab/particles/x.vtp: write failed", "/data/jobs/ab", "") ==
        "particles/x.vtp: write failed");
  CHECK(hide_path("cannot open /data/jobs/ab", "/data/jobs/ab/", "") == "cannot open .");
  CHECK(hide_path("in /data/jobs/cd/checkpoint.bin", "/data", "<data>") == "in <data>/jobs/cd/checkpoint.bin");
  CHECK(hide_path("rel/a and " + fs::absolute("rel").string() + "/b", "rel", "") == "a and b");
  CHECK(hide_path("nothing here", "/", "") == "nothing here");
}
