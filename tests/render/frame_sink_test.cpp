// The run driver's hook: frames named by step / frame_every into OUT/frames, plots at finish.
#include "render/frame_sink.h"

#include "core/parallel.h"
#include "render/frame_writer.h"
#include "render/png_io.h"
#include "support.h"

#include <catch2/catch.hpp>

#include <cstdlib>

#include <omp.h>

using namespace sphdrop;

namespace {
RunConfig config_with(std::initializer_list<const char*> assignments) {
  config::json doc = config::defaults();
  for (const char* a : assignments) config::apply_override(doc, a);
  return RunConfig::from_json(doc);
}
}  // namespace

TEST_CASE("frame index: step / frame_every, rounded up; 0 without a grid", "[sink]") {
  CHECK(render::frame_index(0, 1000) == 0);
  CHECK(render::frame_index(5000, 1000) == 5);
  CHECK(render::frame_index(130500, 1000) == 131);
  CHECK(render::frame_index(777, 0) == 0);
}

TEST_CASE("the sink writes frames and, at the end, energy.png and shape.png", "[sink]") {
  const auto out = test::scratch_dir("sink_run");
  test::write_synthetic_run(out, config::json::object(), 1, 0.0);  // for energy.csv
  const RunConfig config = config_with({"output.frame_every=200", "output.frame.width=240",
                                        "output.frame.height=240"});
  auto sink = render::make_frame_sink(config);
  REQUIRE(sink);
  for (long step : {0L, 200L, 400L, 530L})
    sink->frame(test::synthetic_drop(12, 1.0 + step / 1000.0, step * 0.005, step), out);
  sink->finish(out);
  for (const char* name : {"frame_00000.png", "frame_00001.png", "frame_00002.png", "frame_00003.png"}) {
    INFO(name);
    CHECK(std::filesystem::exists(out / "frames" / name));
  }
  CHECK(render::read_png(out / "frames" / "frame_00003.png").text.at("Step") == "530");
  CHECK(std::filesystem::exists(out / "frames" / "view.json"));
  const auto energy = render::read_png(out / "energy.png");
  const auto shape = render::read_png(out / "shape.png");
  CHECK(energy.image.width() == 1000);
  CHECK(shape.image.width() == 1000);
  CHECK(energy.text.at("Title") == "energy");
}

TEST_CASE("the sink encodes movie.mp4 at the end, and says why when it cannot", "[sink][movie]") {
  const auto out = test::scratch_dir("sink_movie");
  test::write_synthetic_run(out, config::json::object(), 1, 0.0);
  const RunConfig config = config_with({"output.frame_every=100", "output.frame.width=101",
                                        "output.frame.height=101", "output.movie_fps=4"});
  {
    auto sink = render::make_frame_sink(config);
    for (long step = 0; step <= 500; step += 100)
      sink->frame(test::synthetic_drop(12, 1.0 + step / 1000.0, step * 0.005, step), out);
    sink->finish(out);
    REQUIRE(sink->notes().size() == 1);
    CHECK(sink->notes()[0].rfind("movie.mp4: 6 frames at 4 fps, ", 0) == 0);
    CHECK(std::filesystem::file_size(out / "movie.mp4") > 0);
  }
  std::filesystem::remove(out / "movie.mp4");
  {  // no ffmpeg on PATH: finish still succeeds, the note says why
    const std::string path = std::getenv("PATH");
    setenv("PATH", "/nonexistent", 1);
    auto sink = render::make_frame_sink(config);
    sink->finish(out);
    setenv("PATH", path.c_str(), 1);
    CHECK(sink->notes() == std::vector<std::string>{
        "no movie: the program 'ffmpeg' was not found on PATH (Debian package ffmpeg)"});
    CHECK_FALSE(std::filesystem::exists(out / "movie.mp4"));
    CHECK(std::filesystem::exists(out / "energy.png"));
  }
  {  // output.movie = false: no movie, nothing to say
    auto sink = render::make_frame_sink(config_with({"output.movie=false"}));
    sink->finish(out);
    CHECK(sink->notes().empty());
    CHECK_FALSE(std::filesystem::exists(out / "movie.mp4"));
  }
}

TEST_CASE("no sink when frames are off; bad options fail at creation", "[sink]") {
  CHECK(render::make_frame_sink(config_with({"output.frames=false"})) == nullptr);
  RunConfig config = config_with({});
  config.output.frame.colormap = "jet";  // as if the schema were bypassed
  CHECK_THROWS_WITH(render::make_frame_sink(config), Catch::StartsWith("output.frame.colormap"));
}

TEST_CASE("finish names a missing energy.csv", "[sink]") {
  const auto out = test::scratch_dir("sink_no_csv");
  auto sink = render::make_frame_sink(config_with({}));
  CHECK_THROWS_WITH(sink->finish(out), Catch::Contains("energy.csv"));
}

TEST_CASE("frames are drawn on the sink's own thread from copies", "[sink]") {
  const auto out = test::scratch_dir("sink_thread");
  test::write_synthetic_run(out, config::json::object(), 1, 0.0);
  auto sink = render::make_frame_sink(config_with({"output.frame_every=100", "output.frame.width=200",
                                                   "output.frame.height=200"}));
  // The caller's frame may change or vanish as soon as frame() returns.
  for (long step = 0; step <= 500; step += 100) {
    FrameData frame = test::synthetic_drop(10, 1.0, step * 0.005, step);
    sink->frame(frame, out);
    frame.x.assign(frame.x.size(), 1e9);  // what the driver does next to its own copy
  }
  sink->finish(out);  // waits for every queued frame
  for (int k = 0; k <= 5; ++k) {
    const auto path = out / "frames" / render::frame_file_name(k);
    REQUIRE(std::filesystem::exists(path));
    CHECK(render::read_png(path).text.at("Step") == std::to_string(100 * k));
  }
  // The run's kernel settings are captioned on the right of the title band.
  const auto a = render::read_png(out / "frames" / "frame_00000.png").image;
  CHECK(test::ink(a, {100, 0, 100, 25}, render::kWhite).count > 20);
}

TEST_CASE("with the run's threads on every core, frame() returns once its frame is written",
          "[sink]") {
  const auto out = test::scratch_dir("sink_waits");
  const int before = omp_get_max_threads();
  omp_set_num_threads(available_cores());
  REQUIRE_FALSE(core_beside_team());
  {
    auto sink = render::make_frame_sink(config_with({"output.frame_every=100",
                                                     "output.frame.width=160",
                                                     "output.frame.height=160"}));
    for (long step = 0; step <= 300; step += 100) {
      sink->frame(test::synthetic_drop(10, 1.0, step * 0.005, step), out);
      CHECK(std::filesystem::exists(out / "frames" / render::frame_file_name(step / 100)));
    }
  }
  omp_set_num_threads(available_cores() + 1);
  CHECK_FALSE(core_beside_team());
  if (available_cores() > 1) {
    omp_set_num_threads(available_cores() - 1);
    CHECK(core_beside_team());
  }
  omp_set_num_threads(before);
}

TEST_CASE("a frame that fails on the drawing thread is reported by the next call", "[sink]") {
  const auto out = test::scratch_dir("sink_error");
  auto sink = render::make_frame_sink(config_with({"output.frame.style=field", "output.frame.color_by=pressure",
                                                   "output.frame.width=100", "output.frame.height=100"}));
  FrameData frame = test::synthetic_drop(6, 1.0, 0.0, 0);  // it has no pressure field
  sink->frame(frame, out);
  bool reported = false;
  try {
    for (int i = 1; i < 5; ++i) sink->frame(frame, out);
    sink->finish(out);
  } catch (const std::invalid_argument& e) {
    reported = std::string(e.what()).find("output.frame.color_by") == 0;
  }
  CHECK(reported);
}

TEST_CASE("destroying the sink of a stopped run writes the frames already queued", "[sink]") {
  const auto out = test::scratch_dir("sink_stopped");
  {
    auto sink = render::make_frame_sink(config_with({"output.frame_every=1", "output.frame.width=100",
                                                     "output.frame.height=100"}));
    for (long step = 0; step < 3; ++step) sink->frame(test::synthetic_drop(6, 1.0, step * 0.005, step), out);
  }  // no finish(): the run was stopped
  for (int k = 0; k < 3; ++k) CHECK(std::filesystem::exists(out / "frames" / render::frame_file_name(k)));
}
