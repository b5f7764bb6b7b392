// sphdrop render: all snapshots re-rendered with other options, the run's view kept.
#include "render/rerender.h"

#include "render/frame_state.h"
#include "render/png_io.h"
#include "support.h"

#include <catch2/catch.hpp>

#include <fstream>

using namespace sphdrop;
using namespace sphdrop::render;

TEST_CASE("re-render writes one frame per snapshot with the new options", "[rerender]") {
  const auto dir = test::scratch_dir("rerender");
  test::write_synthetic_run(dir, config::json::object(), 4, 30.0);
  std::filesystem::create_directories(dir / "frames");
  FrameState state;
  state.view = {-30, 30, -30, 30};
  save_frame_state(dir / "frames" / "view.json", state);
  std::ofstream(dir / "frames" / "frame_00099.png") << "stale";
  std::ofstream(dir / "frames" / "notes.txt") << "kept";

  RerenderRequest request;
  request.run = dir;
  request.overrides = {"output.frame.style=field", "output.frame.color_by=temperature",
                       "output.frame.width=200", "output.frame.height=200"};
  std::vector<std::pair<size_t, size_t>> progress;
  const auto result = rerender_frames(request, [&](size_t done, size_t total) { progress.emplace_back(done, total); });
  CHECK(result.frames == 4);
  REQUIRE(progress.size() == 4);
  CHECK(progress.back() == std::pair<size_t, size_t>{4, 4});
  CHECK(result.removed == 1);
  CHECK_FALSE(std::filesystem::exists(dir / "frames" / "frame_00099.png"));
  CHECK(std::filesystem::exists(dir / "frames" / "notes.txt"));
  const PngFile last = read_png(dir / "frames" / "frame_00003.png");
  CHECK(last.image.width() == 200);
  CHECK(last.text.at("Style") == "field temperature viridis");
  CHECK(last.text.at("View") == "-30 30 -30 30");  // the run's view.json kept
  CHECK(std::stod(last.text.at("Time")) == Approx(30.0));
  const auto saved = load_frame_state(dir / "frames" / "view.json");
  REQUIRE(saved);
  CHECK(saved->limits.count("temperature") == 1);

  request.refit = true;
  request.frames_dir = dir / "other";
  rerender_frames(request);
  CHECK(read_png(dir / "other" / "frame_00000.png").text.at("View") != "-30 30 -30 30");
}

TEST_CASE("re-render rejects overrides naming the key", "[rerender]") {
  const auto dir = test::scratch_dir("rerender_bad");
  test::write_synthetic_run(dir, config::json::object(), 2, 10.0);
  RerenderRequest request;
  request.run = dir;
  request.overrides = {"output.frame.width=100000"};
  CHECK_THROWS_WITH(rerender_frames(request), Catch::Contains("/output/frame/width"));
  request.overrides = {"output.frame.style=field", "output.frame.color_by=pressure"};
  CHECK_THROWS_WITH(rerender_frames(request), Catch::StartsWith("output.frame.color_by"));
  request.overrides = {};
  request.run = dir / "nope";
  CHECK_THROWS_WITH(rerender_frames(request), Catch::Contains("nope"));
}
