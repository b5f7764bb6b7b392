// Run folders: configuration and snapshots; overrides limited to output.frame.*.
#include "render/run_directory.h"

#include "support.h"

#include <catch2/catch.hpp>

#include <fstream>

using namespace sphdrop;

TEST_CASE("a run folder gives its configuration and time-ordered snapshots", "[run]") {
  const auto dir = test::scratch_dir("run_dir");
  test::write_synthetic_run(dir, {{"kernel", {{"dilation", 2.5}}}}, 5, 40.0);
  const auto run = render::RunDirectory::open(dir);
  CHECK(run.config()["kernel"]["dilation"] == 2.5);
  REQUIRE(run.snapshots().size() == 5);
  CHECK(run.nearest(-3) == 0);
  CHECK(run.nearest(21) == 2);
  CHECK(run.nearest(1e9) == 4);
  const FrameData f = run.load(4);
  CHECK(f.time == Approx(40.0));
  CHECK(f.fields.count("speed") == 1);
  CHECK_THROWS(run.load(5));
}

TEST_CASE("broken run folders are named with what is missing", "[run]") {
  const auto dir = test::scratch_dir("run_dir_broken");
  CHECK_THROWS_WITH(render::RunDirectory::open(dir / "nope"), Catch::Contains("no such directory"));
  CHECK_THROWS_WITH(render::RunDirectory::open(dir), Catch::Contains("no run.json"));
  std::ofstream(dir / "run.json") << "{\"program\": \"sphdrop\"}";
  CHECK_THROWS_WITH(render::RunDirectory::open(dir), Catch::Contains("\"config\""));
  std::ofstream(dir / "run.json") << "{\"config\": {}}";
  CHECK_THROWS_WITH(render::RunDirectory::open(dir), Catch::Contains("particles.pvd"));
}

TEST_CASE("render overrides are output.frame.* keys, validated", "[run]") {
  const auto dir = test::scratch_dir("run_dir_overrides");
  test::write_synthetic_run(dir, config::json::object(), 2, 10.0);
  const auto run = render::RunDirectory::open(dir);
  CHECK(render::frame_config(run, {"output.frame.style=field"}).output.frame.style == "field");
  CHECK_THROWS_WITH(render::frame_config(run, {"kernel.adke.k=2"}), Catch::Contains("/kernel/adke/k"));
  CHECK_THROWS_WITH(render::frame_config(run, {"output.frame.colormap=jet"}),
                    Catch::Contains("/output/frame/colormap"));
  CHECK_THROWS_WITH(render::frame_config(run, {"output.frame.widht=3"}),
                    Catch::Contains("/output/frame/widht"));
  CHECK_THROWS_WITH(render::frame_config(run, {"output.frame.width=0"}),
                    Catch::Contains("/output/frame/width"));
}

TEST_CASE("a 3-D snapshot gives z positions and velocity components", "[run]") {
  const auto dir = test::scratch_dir("run_dir_3d");
  test::write_synthetic_run(dir, {{"dimension", 3}, {"initial", {{"lattice", {8, 8, 8}}}}}, 2, 10.0);
  const FrameData f = render::RunDirectory::open(dir).load(0);
  const FrameData expected = test::synthetic_ball(8, 1.3, 0.0, 0);
  CHECK(f.dimension == 3);
  REQUIRE(f.size() == expected.size());
  REQUIRE(f.z.size() == f.size());
  const auto& v = f.vectors.at("velocity");
  REQUIRE(v.size() == 3 * f.size());
  for (size_t i = 0; i < f.size(); i += 17) {
    CHECK(f.z[i] == Approx(expected.z[i]));
    for (int c = 0; c < 3; ++c) CHECK(v[3 * i + c] == Approx(expected.vectors.at("velocity")[3 * i + c]));
  }
  const FrameData flat = render::RunDirectory::open(dir.parent_path() / "run_dir").load(0);
  CHECK(flat.z.empty());
  CHECK(flat.vectors.at("velocity").size() == 3 * flat.size());
}
