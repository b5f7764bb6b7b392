// `sphdrop sweep`'s engine on tiny runs: every point run, analysed and summarised, failures
// kept as rows, finished points reused, the combined sheet laid out for the number of points.
#include "sweep/local_sweep.h"

#include "render/png_io.h"
#include "sweep/sweep_sheet.h"
#include "sweep_test_support.h"

#include <catch2/catch.hpp>

#include <fstream>
#include <map>
#include <sstream>

using namespace sphdrop;
using sweep::json;
namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Stands in for `sphdrop analyze`: writes an analysis.json with the run's folder name length.
std::string fake_analyze(const fs::path& dir) {
  std::ofstream(dir / "analysis.json") << json{{"history", {{"ke_max", 0.25}}}}.dump();
  return "";
}

}  // namespace

TEST_CASE("a local sweep runs every point, summarises and draws them", "[sweep][local]") {
  test::Scratch scratch("local");
  json base = test::tiny_run(30);
  base["output"]["movie"] = false;
  const json doc = {{"base", base},
                    {"vary", {{"kernel.adke.k", {0.8, 1.0}}, {"fluid.shear_viscosity", {0.5, 1.0}}}}};
  const auto plan = sweep::plan_sweep(doc, 16);
  std::map<std::string, std::string> ends;
  int ticks = 0;
  sweep::LocalSweepOptions options;
  options.out = scratch.path;
  options.jobs = 2;
  options.analyze = fake_analyze;
  options.on_point_done = [&](const sweep::SweepPoint& p, const sweep::PointState& s) { ends[p.name] = s.status; };
  options.on_tick = [&](const std::vector<sweep::PointState>& states) {
    ++ticks;
    CHECK(states.size() == 4);
  };
  const auto r = sweep::run_local_sweep(plan, doc, options);
  CHECK(r.successful == 4);
  CHECK(r.failed == 0);
  CHECK(ends == std::map<std::string, std::string>{
                    {"p01", "successful"}, {"p02", "successful"}, {"p03", "successful"}, {"p04", "successful"}});
  for (const char* p : {"p01", "p02", "p03", "p04"}) {
    INFO(p);
    CHECK(fs::exists(scratch.path / p / "energy.csv"));
    CHECK(fs::exists(scratch.path / p / "frames" / "frame_00003.png"));
  }
  // each run got its own point's configuration
  const json p03 = config::read_json_file((scratch.path / "p03" / "run.json").string());
  CHECK(p03["config"]["kernel"]["adke"]["k"] == 0.8);
  CHECK(p03["config"]["fluid"]["shear_viscosity"] == 1.0);

  const auto table = test::parse_csv(read_text(r.summary));
  REQUIRE(table.size() == 5);
  CHECK(table[0][2] == "fluid.shear_viscosity");
  CHECK(table[3][0] == "p03");
  CHECK(table[3][4] == "successful");
  const auto ke = std::find(table[0].begin(), table[0].end(), "ke_max") - table[0].begin();
  CHECK(table[3][static_cast<std::size_t>(ke)] == "0.25");

  const json recorded = config::read_json_file((scratch.path / "sweep.json").string());
  CHECK(recorded["sweep"] == doc);
  CHECK(recorded["points"][2]["label"] == "fluid.shear_viscosity=1.0, kernel.adke.k=0.8");

  REQUIRE(r.sheet_problem.empty());
  const auto sheet = render::read_png(r.sheet).image;
  const auto grid = sweep::sheet_grid(4);
  CHECK(sheet.width() == 2 * grid.panel_px + 3 * std::max(4, grid.panel_px / 40));

  // again: the finished points are reused, not rerun
  const auto before = fs::last_write_time(scratch.path / "p02" / "energy.csv");
  ends.clear();
  const auto again = sweep::run_local_sweep(plan, doc, options);
  CHECK(again.successful == 4);
  CHECK(ends.at("p02") == "reused");
  CHECK(fs::last_write_time(scratch.path / "p02" / "energy.csv") == before);
}

TEST_CASE("a failing point is a failed row; the others go on", "[sweep][local]") {
  test::Scratch scratch("local_fail");
  json base = test::tiny_run(20);
  base["output"]["movie"] = false;
  const json doc = {{"base", base},
                    {"points", {{{"initial.from_checkpoint", "/nonexistent/checkpoint.bin"}},
                                {{"initial.from_checkpoint", nullptr}}}}};
  const auto plan = sweep::plan_sweep(doc, 16);
  sweep::LocalSweepOptions options;
  options.out = scratch.path;
  options.jobs = 1;
  const auto r = sweep::run_local_sweep(plan, doc, options);
  CHECK(r.successful == 1);
  CHECK(r.failed == 1);
  CHECK(r.results[0].status == "failed");
  CHECK(r.results[0].message.find("initial.from_checkpoint") != std::string::npos);
  CHECK(r.results[1].status == "successful");
  const auto table = test::parse_csv(read_text(r.summary));
  REQUIRE(table.size() == 3);
  CHECK(table[1].back().find("initial.from_checkpoint") != std::string::npos);
  CHECK(fs::exists(r.sheet));  // the successful point alone
}

TEST_CASE("sheet layout: figure-1 columns up to 6 points, a grid beyond", "[sweep]") {
  CHECK(sweep::sheet_grid(1).columns == 1);
  CHECK(sweep::sheet_grid(4).columns == 2);
  CHECK(sweep::sheet_grid(6).columns == 2);
  CHECK(sweep::sheet_grid(6).panel_px == 600);
  CHECK(sweep::sheet_grid(7).columns == 3);
  CHECK(sweep::sheet_grid(7).panel_px == 800);
  CHECK(sweep::sheet_grid(30).columns == 6);
  CHECK(sweep::sheet_grid(30).panel_px == 400);
  CHECK(sweep::sheet_grid(400).panel_px == 160);
}

TEST_CASE("captions: the paper's kernel caption, or the varied values", "[sweep]") {
  const auto kernels = sweep::plan_sweep(
      {{"points", {{{"kernel.dilation", 4}, {"kernel.adke.k", 0.6}, {"kernel.adke.sensitivity", 0.8}}}}}, 8);
  CHECK(sweep::point_caption(kernels, kernels.points[0]) == "D = 4, k = 0.6, \u03B5 = 0.8");
  const auto viscous = sweep::plan_sweep({{"vary", {{"fluid.shear_viscosity", {0.5}}, {"kernel.adke.k", {0.9}}}}}, 8);
  CHECK(sweep::point_caption(viscous, viscous.points[0]) == "shear_viscosity = 0.5, k = 0.9");
}
