#include "core/config/run_config.h"
#include "core/config/schema.h"

#include <catch2/catch.hpp>

#include <fstream>
#include <functional>

using namespace sphdrop;
using config::json;

namespace {
std::vector<std::string> pointers(const json& input) {
  std::vector<std::string> out;
  for (const auto& p : config::validate(input)) out.push_back(p.pointer + ": " + p.detail);
  return out;
}
}  // namespace

TEST_CASE("defaults reproduce the paper's formation run", "[config]") {
  const RunConfig c = RunConfig::from_json(json::object());
  CHECK(c.physics.dimension == 2);
  CHECK(van_der_waals(c.physics).a == 2.0);
  CHECK(van_der_waals(c.physics).b == 0.5);
  CHECK(c.physics.h0 == Approx(2.25));
  CHECK(c.physics.dt == 0.005);
  CHECK(c.steps == 130000);
  CHECK(c.initial.lattice == std::vector<int>{30, 30});
  CHECK(c.particle_count() == 900);
  CHECK(c.normalised["kernel"]["cohesion_range"] == 2.0);
}

TEST_CASE("bad configurations are rejected, every problem named by its key", "[config]") {
  const json bad = {{"fluid", {{"b", -1}, {"viscosity", 2}}},
                    {"kernel", {{"adke", {{"k", "big"}, {"sensitivity", 1.5}}}}},
                    {"time", {{"steps", 2.5}}},
                    {"output", {{"frame", {{"colormap", "jet"}, {"width", 0}}}}},
                    {"extra", true}};
  const auto p = pointers(bad);
  auto has = [&](const std::string& s) {
    return std::any_of(p.begin(), p.end(), [&](const std::string& x) { return x.rfind(s, 0) == 0; });
  };
  CHECK(has("/fluid/b: must be in (0"));
  CHECK(has("/fluid/viscosity: unknown key"));
  CHECK(has("/kernel/adke/k: must be a number"));
  CHECK(has("/kernel/adke/sensitivity: must be in [0, 1]"));
  CHECK(has("/time/steps: must be an integer"));
  CHECK(has("/output/frame/colormap: must be one of"));
  CHECK(has("/output/frame/width: must be in"));
  CHECK(has("/extra: unknown key"));
  CHECK(p.size() == 8);
  CHECK_THROWS_AS(RunConfig::from_json(bad), config::ConfigError);
  CHECK_THROWS_WITH(RunConfig::from_json(bad), Catch::Contains("/fluid/b"));
}

TEST_CASE("cross-field rules", "[config]") {
  CHECK(pointers({{"dimension", 3}}) ==
        std::vector<std::string>{"/initial/lattice: must have 3 entries for dimension 3"});
  CHECK(pointers({{"output", {{"frame", {{"limits", {2, 1}}}}}}}).size() == 1);
  CHECK(pointers({{"initial", {{"lattice", {30, 0}}}}}).size() == 1);
  CHECK(pointers({{"fluid", "x"}}) == std::vector<std::string>{"/fluid: must be an object"});
  CHECK(pointers(json::array()).size() == 1);
  CHECK(pointers({{"initial", {{"lattice", {2000, 2000, 2000}}}}, {"dimension", 3}}).size() == 1);
}

TEST_CASE("key overrides (--set) parse JSON values and reject unknown keys", "[config]") {
  json doc = json::object();
  config::apply_override(doc, "time.steps=2000");
  config::apply_override(doc, "kernel.adke.k=0.6");
  config::apply_override(doc, "physics.energy_form=asymmetric");
  config::apply_override(doc, "initial.lattice=[8,8]");
  const RunConfig c = RunConfig::from_json(doc);
  CHECK(c.steps == 2000);
  CHECK(c.physics.adke_k == 0.6);
  CHECK(c.physics.energy_form == EnergyForm::Asymmetric);
  CHECK(c.particle_count() == 64);
  CHECK_THROWS_WITH(config::apply_override(doc, "time.stepz=1"), Catch::Contains("/time/stepz"));
  CHECK_THROWS(config::apply_override(doc, "novalue"));
  // found by fuzz/fuzz_config: a JSON number no double holds threw json::out_of_range
  CHECK_THROWS_AS(config::apply_override(doc, "fluid.a=1e999"), config::ConfigError);
  CHECK_THROWS_WITH(config::apply_override(doc, "fluid.a=-1e999"), Catch::Contains("/fluid/a"));
}

TEST_CASE("the JSON Schema is generated from the same table", "[config]") {
  const json s = config::json_schema();
  CHECK(s["properties"]["kernel"]["properties"]["adke"]["properties"]["k"]["default"] == 1.0);
  CHECK(s["properties"]["fluid"]["additionalProperties"] == false);
  CHECK(s["properties"]["output"]["properties"]["frame"]["properties"]["style"]["enum"].size() == 2);
  std::size_t leaves = 0;
  std::function<void(const json&)> count = [&](const json& node) {
    for (const auto& [k, v] : node["properties"].items()) {
      if (v.contains("properties")) count(v); else ++leaves;
    }
  };
  count(s);
  CHECK(leaves == config::parameters().size());
  CHECK(config::markdown_reference().find("`kernel.adke.sensitivity`") != std::string::npos);
}

TEST_CASE("the README's configuration reference is generated from the schema", "[config][docs]") {
  std::ifstream in(std::string(SPHDROP_SOURCE_DIR) + "/README.md");
  REQUIRE(in);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string begin = "<!-- BEGIN CONFIG REFERENCE -->\n", end = "<!-- END CONFIG REFERENCE -->";
  const auto a = text.find(begin), b = text.find(end);
  REQUIRE(a != std::string::npos);
  REQUIRE(b != std::string::npos);
  INFO("run scripts/update-readme.sh after changing core/config/schema.cpp");
  CHECK(text.substr(a + begin.size(), b - a - begin.size()) == config::markdown_reference());
}

TEST_CASE("every default comes from the schema table; a checked document is read without a second validation",
          "[config]") {
  const RunConfig& d = RunConfig::defaults();
  CHECK(d.initial.deformation_increments == config::find_parameter("initial.deformation_increments")->default_value);
  CHECK(d.output.frame.width == config::find_parameter("output.frame.width")->default_value);
  CHECK(default_physics_params().h0 == d.physics.h0);

  const json input = {{"time", {{"steps", 400}}}, {"initial", {{"lattice", {8, 8}}}}};
  const config::Checked checked = config::check(input, "/inputs");
  REQUIRE(checked.valid());
  CHECK(checked.normalised == config::normalise(input));
  const RunConfig c = RunConfig::from_normalised(checked.normalised);
  CHECK(c.steps == 400);
  CHECK(c.normalised == checked.normalised);

  const config::Checked bad = config::check({{"time", {{"steps", -1}}}}, "/inputs");
  CHECK_FALSE(bad.valid());
  CHECK(bad.normalised.is_null());
  CHECK(bad.problems.at(0).pointer == "/inputs/time/steps");
  // from_normalised only reads: a wrong type is an error naming no key, never a crash
  CHECK_THROWS_AS(RunConfig::from_normalised({{"time", {{"steps", "many"}}}}), config::ConfigError);
}
