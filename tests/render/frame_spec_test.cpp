// Frame options: bad values are rejected naming the key, by the run-configuration schema and
// again by the renderer for specs built without it.
#include "render/frame_spec.h"

#include "core/config/run_config.h"

#include <catch2/catch.hpp>

using namespace sphdrop;
using render::FrameSpec;

namespace {
std::string config_error(const std::string& assignment) {
  config::json doc = config::defaults();
  config::apply_override(doc, assignment);
  try {
    RunConfig::from_json(doc);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "accepted";
}
}  // namespace

TEST_CASE("the schema rejects bad frame options naming the key", "[spec]") {
  CHECK_THAT(config_error("output.frame.width=0"), Catch::Contains("/output/frame/width"));
  CHECK_THAT(config_error("output.frame.width=100000"), Catch::Contains("/output/frame/width"));
  CHECK_THAT(config_error("output.frame.height=-3"), Catch::Contains("/output/frame/height"));
  CHECK_THAT(config_error("output.frame.colormap=jet"), Catch::Contains("/output/frame/colormap"));
  CHECK_THAT(config_error("output.frame.style=sketch"), Catch::Contains("/output/frame/style"));
  CHECK_THAT(config_error("output.frame.view=[1,0,0,1]"), Catch::Contains("/output/frame/view"));
  CHECK_THAT(config_error("output.frame.limits=[2,1]"), Catch::Contains("/output/frame/limits"));
  CHECK(config_error("output.frame.colormap=magma") == "accepted");
}

TEST_CASE("the renderer checks specs built by hand, naming the key", "[spec]") {
  FrameSpec s;
  render::validate(s);
  s.width = 0;
  CHECK_THROWS_WITH(render::validate(s), Catch::StartsWith("output.frame.width: 0"));
  s = FrameSpec{};
  s.height = 100000;
  CHECK_THROWS_WITH(render::validate(s), Catch::StartsWith("output.frame.height: 100000"));
  s = FrameSpec{};
  s.colormap = "jet";
  CHECK_THROWS_WITH(render::validate(s), Catch::StartsWith("output.frame.colormap:") && Catch::Contains("jet"));
  s = FrameSpec{};
  s.radius = -1;
  CHECK_THROWS_WITH(render::validate(s), Catch::StartsWith("output.frame.particle_radius"));
  s = FrameSpec{};
  s.limits = {1, 1};
  CHECK_THROWS_WITH(render::validate(s), Catch::StartsWith("output.frame.limits"));
  s = FrameSpec{};
  s.view = {0, 0, 0, 1};
  CHECK_THROWS_WITH(render::validate(s), Catch::StartsWith("output.frame.view"));
  FrameOptions o = RunConfig::defaults().output.frame;
  o.style = "sketch";
  o.particle_radius = 0.3;
  CHECK_THROWS_WITH(render::frame_spec(o, {}, {0, 1}), Catch::StartsWith("output.frame.style"));
}

TEST_CASE("spec from configuration options", "[spec]") {
  config::json doc = config::defaults();
  config::apply_override(doc, "output.frame.style=field");
  config::apply_override(doc, "output.frame.color_by=temperature");
  const RunConfig c = RunConfig::from_json(doc);
  const FrameSpec s = render::frame_spec(c.output.frame, {-1, 1, -2, 2}, {0.1, 0.3});
  CHECK(s.field);
  CHECK(s.color_by == "temperature");
  CHECK(s.radius == Approx(0.4 * c.initial.spacing));
  CHECK(s.view.ymax == 2);
  CHECK(render::field_label("smoothing_length") == "smoothing length h");
}
