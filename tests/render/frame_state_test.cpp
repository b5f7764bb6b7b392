// view.json: round trip, missing file, corrupt file named; colour limits of a field.
#include "render/frame_state.h"

#include "support.h"

#include <catch2/catch.hpp>

#include <fstream>

using namespace sphdrop::render;

TEST_CASE("frame state round trip through view.json", "[state]") {
  const auto dir = sphdrop::test::scratch_dir("state_round_trip");
  CHECK_FALSE(load_frame_state(dir / "view.json").has_value());
  FrameState s;
  s.view = {-12.5, 12.5, -3, 22};
  s.first_step = 400;
  s.limits["density"] = {0.8, 1.25};
  save_frame_state(dir / "view.json", s);
  const auto back = load_frame_state(dir / "view.json");
  REQUIRE(back);
  CHECK(back->view.as_array() == s.view.as_array());
  CHECK(back->first_step == 400);
  CHECK(back->limits.at("density") == s.limits.at("density"));
  std::ofstream(dir / "bad.json") << "{\"view\": [1, 0, 0, 1]}";
  CHECK_THROWS_WITH(load_frame_state(dir / "bad.json"), Catch::Contains("bad.json"));
  std::ofstream(dir / "junk.json") << "{";
  CHECK_THROWS_WITH(load_frame_state(dir / "junk.json"), Catch::Contains("junk.json"));
}

TEST_CASE("colour limits from a field", "[state]") {
  sphdrop::FrameData f;
  f.x = f.y = {0, 0, 0};
  f.fields["density"] = {1.0, NAN, 3.0};
  f.fields["mass"] = {2.0, 2.0, 2.0};
  CHECK(field_limits(f, "density") == std::array<double, 2>{1.0, 3.0});
  const auto flat = field_limits(f, "mass");
  CHECK(flat[0] < 2.0);
  CHECK(flat[1] > 2.0);
  CHECK_THROWS_WITH(field_limits(f, "speed"), Catch::StartsWith("output.frame.color_by") && Catch::Contains("speed"));
}
