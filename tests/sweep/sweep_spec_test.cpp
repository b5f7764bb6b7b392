// Sweep documents: expansion of grids and lists, every problem reported with its pointer, the
// figure-1 preset equal to the four single-run presets.
#include "sweep/sweep_spec.h"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace sphdrop;
using sweep::json;

namespace {

std::vector<std::string> pointers(const std::vector<config::Problem>& problems) {
  std::vector<std::string> out;
  for (const auto& p : problems) out.push_back(p.pointer);
  return out;
}

std::string detail_at(const std::vector<config::Problem>& problems, const std::string& pointer) {
  for (const auto& p : problems)
    if (p.pointer == pointer) return p.detail;
  return "(no problem at " + pointer + ")";
}

json small_base() { return {{"initial", {{"lattice", {6, 6}}}}, {"time", {{"steps", 10}}}}; }

}  // namespace

TEST_CASE("a grid expands with the first key slowest, each point a full configuration", "[sweep]") {
  const json doc = {{"base", small_base()},
                    {"vary", {{"kernel.adke.k", {0.6, 0.9}}, {"fluid.shear_viscosity", {0.5, 1, 2}}}}};
  const auto plan = sweep::plan_sweep(doc, 64);
  REQUIRE(plan.points.size() == 6);
  CHECK(plan.keys == std::vector<std::string>{"fluid.shear_viscosity", "kernel.adke.k"});
  CHECK(plan.points[0].name == "p01");
  CHECK(plan.points[5].name == "p06");
  CHECK(plan.points[1].label == "fluid.shear_viscosity=0.5, kernel.adke.k=0.9");
  CHECK(plan.points[2].label == "fluid.shear_viscosity=1, kernel.adke.k=0.6");
  const auto& c = plan.points[5].config;
  CHECK(c["fluid"]["shear_viscosity"] == 2.0);
  CHECK(c["kernel"]["adke"]["k"] == 0.9);
  CHECK(c["initial"]["lattice"] == json::array({6, 6}));  // from the base
  CHECK(c["fluid"]["a"] == 2.0);                          // defaults filled in
  CHECK(plan.base["time"]["steps"] == 10);
}

TEST_CASE("listed points are crossed with the grid", "[sweep]") {
  const json doc = {{"base", small_base()},
                    {"points", {{{"kernel.dilation", 3}}, {{"kernel.dilation", 4}, {"kernel.adke.k", 0.6}}}},
                    {"vary", {{"fluid.shear_viscosity", {1, 2}}}}};
  const auto plan = sweep::plan_sweep(doc, 64);
  REQUIRE(plan.points.size() == 4);
  CHECK(plan.points[0].label == "kernel.dilation=3, fluid.shear_viscosity=1");
  CHECK(plan.points[3].label == "kernel.adke.k=0.6, kernel.dilation=4, fluid.shear_viscosity=2");
  CHECK(plan.keys == std::vector<std::string>{"kernel.adke.k", "kernel.dilation", "fluid.shear_viscosity"});
  CHECK(plan.points[3].origins == json{{"kernel.dilation", "/points/1/kernel.dilation"},
                                       {"kernel.adke.k", "/points/1/kernel.adke.k"},
                                       {"fluid.shear_viscosity", "/vary/fluid.shear_viscosity/1"}});
  CHECK_FALSE(plan.points[0].values.contains("kernel.adke.k"));  // empty cell, base value
  CHECK(plan.points[0].config["kernel"]["adke"]["k"] == 1.0);
}

TEST_CASE("every problem of a sweep is reported at once, with its pointer", "[sweep]") {
  const json doc = {{"base", {{"time", {{"steps", -5}}}}},
                    {"points", {{{"kernel.adke.k", 20}}, 7, {{"fluid.viscosity", 1}}, {{"fluid.b", 0.4}}}},
                    {"vary", {{"fluid.b", {0.5, "x"}}, {"output.frames", json::array()}}},
                    {"colour", "red"}};
  const auto problems = sweep::check_sweep(doc, 64, "/inputs");
  CHECK(detail_at(problems, "/inputs/colour") == "unknown member (base, points, vary)");
  CHECK(detail_at(problems, "/inputs/base/time/steps") == "must be in [0, 1e+08]");
  CHECK(detail_at(problems, "/inputs/points/0/kernel.adke.k") == "must be in (0, 10]");
  CHECK(detail_at(problems, "/inputs/points/1") == "must be an object of key -> value");
  CHECK(detail_at(problems, "/inputs/points/2/fluid.viscosity") == "unknown key fluid.viscosity");
  CHECK(detail_at(problems, "/inputs/points/3/fluid.b") == "also in \"vary\"; give each key in one of them");
  CHECK(detail_at(problems, "/inputs/vary/fluid.b/1") == "must be a number");
  CHECK(detail_at(problems, "/inputs/vary/output.frames") == "must be a non-empty array of values");
  CHECK(problems.size() == 8);
  CHECK_THROWS_AS(sweep::plan_sweep(doc, 64), config::ConfigError);
}

TEST_CASE("sizes are limited before anything is expanded", "[sweep]") {
  json values = json::array();
  for (int i = 0; i < 1000; ++i) values.push_back(0.001 * (i + 1));
  const json huge = {{"vary", {{"kernel.adke.k", values}, {"fluid.shear_viscosity", values},
                               {"fluid.bulk_viscosity", values}}}};
  auto problems = sweep::check_sweep(huge, 64);
  REQUIRE(problems.size() == 3);  // each axis alone is already too long
  CHECK(problems[0].detail == "1000 values exceed the limit of 64");

  const json grid = {{"vary", {{"kernel.adke.k", {0.5, 0.6, 0.7}}, {"fluid.shear_viscosity", {1, 2, 3}}}}};
  problems = sweep::check_sweep(grid, 8, "/inputs");
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].pointer == "/inputs");
  CHECK(problems[0].detail == "9 points exceed the limit of 8");

  CHECK(pointers(sweep::check_sweep({{"base", small_base()}}, 8)) == std::vector<std::string>{""});
  CHECK(sweep::check_sweep(json::array(), 8).at(0).detail ==
        "must be an object {\"base\", \"points\", \"vary\"}");
}

TEST_CASE("a combination that no single value breaks is named by its point", "[sweep]") {
  const json doc = {{"base", small_base()}, {"vary", {{"dimension", {2, 3}}}}};
  const auto problems = sweep::check_sweep(doc, 8, "/inputs");
  REQUIRE(problems.size() == 1);
  CHECK(problems[0].pointer == "/inputs/vary");
  CHECK(problems[0].detail == "point p02 (dimension=3): /initial/lattice: must have 3 entries for dimension 3");
}

TEST_CASE("vary options: values as JSON where they parse, arrays kept whole", "[sweep]") {
  json doc = {{"base", json::object()}};
  sweep::add_vary_option(doc, "kernel.adke.k=0.6,0.9");
  sweep::add_vary_option(doc, "initial.lattice=[20,20],[30, 30]");
  sweep::add_vary_option(doc, "output.frame.style=paper,field");
  CHECK(doc["vary"]["kernel.adke.k"] == json::array({0.6, 0.9}));
  CHECK(doc["vary"]["initial.lattice"] == json::parse("[[20,20],[30,30]]"));
  CHECK(doc["vary"]["output.frame.style"] == json::array({"paper", "field"}));
  CHECK(sweep::plan_sweep(doc, 64).points.size() == 8);
  CHECK_THROWS_WITH(sweep::add_vary_option(doc, "kernel.k=1,2"), "/kernel/k: --vary: unknown key");
  CHECK_THROWS_WITH(sweep::add_vary_option(doc, "kernel.adke.k="),
                    "/: --vary needs key.path=v1,v2,..., got 'kernel.adke.k='");
}

TEST_CASE("examples/fig1-sweep.json is figure 1: the four single-run presets", "[sweep][presets]") {
  const std::filesystem::path examples = std::filesystem::path(SPHDROP_SOURCE_DIR) / "examples";
  const json doc = config::read_json_file((examples / "fig1-sweep.json").string());
  REQUIRE(sweep::is_sweep_document(doc));
  const auto plan = sweep::plan_sweep(doc, 64);
  REQUIRE(plan.points.size() == 4);
  const char* presets[] = {"fig1-fixed.json", "fig1-adke-d3.json", "fig1-adke-d4.json", "fig1-adke-d5.json"};
  for (int i = 0; i < 4; ++i) {
    INFO(presets[i]);
    CHECK(plan.points[i].config == config::normalise(config::read_json_file((examples / presets[i]).string())));
  }
}
