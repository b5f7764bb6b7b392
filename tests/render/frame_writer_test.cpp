// Frames of a run: one view box for all of them (metadata and pixels), file names, tEXt.
#include "render/frame_writer.h"

#include "render/frame_layout.h"
#include "render/png_io.h"
#include "support.h"

#include <catch2/catch.hpp>

using namespace sphdrop;
using namespace sphdrop::render;

namespace {
FrameOptions small_options() {
  FrameOptions o = RunConfig::defaults().output.frame;
  o.width = o.height = 300;
  o.particle_radius = 0.3;
  return o;
}

/// A drop plus one marker particle that never moves, at (20, 20).
FrameData with_marker(FrameData f) {
  f.x.push_back(20.0);
  f.y.push_back(20.0);
  for (auto& [name, values] : f.fields) values.push_back(values.back());
  return f;
}
}  // namespace

TEST_CASE("frame file names are zero-padded for ffmpeg", "[writer]") {
  CHECK(frame_file_name(0) == "frame_00000.png");
  CHECK(frame_file_name(42) == "frame_00042.png");
  CHECK(frame_file_name(123456) == "frame_123456.png");
  CHECK_THROWS(frame_file_name(-1));
}

TEST_CASE("all frames of a run share the view box fixed by the first", "[writer]") {
  const auto dir = test::scratch_dir("writer_shared_view");
  FrameWriter writer(small_options(), dir);
  // The drop changes shape and drifts; the marker must land on the same pixel every time.
  const FrameData first = with_marker(test::synthetic_drop(16, 1.0, 0.0, 0));
  const FrameData later = with_marker(test::synthetic_drop(16, 1.6, 20.0, 4000, 1.5, -1.0));
  writer.write(first, 0);
  writer.write(later, 1);
  const PngFile a = read_png(dir / "frame_00000.png"), b = read_png(dir / "frame_00001.png");
  CHECK(a.text.at("View") == b.text.at("View"));
  CHECK(a.text.at("Step") == "0");
  CHECK(b.text.at("Step") == "4000");
  CHECK(b.text.at("Time") == "20");
  CHECK(a.text.at("Software").rfind("sphdrop ", 0) == 0);
  CHECK(a.text.at("Style") == "paper");
  REQUIRE(writer.spec());
  const ViewBox view = writer.spec()->view;
  CHECK(view.xmax > 20.3);  // the first frame's extent (marker included) plus the margin
  const FrameLayout layout = layout_frame(300, 300, view, false);
  const PlotMapping m{view, layout.plot};
  const int mx = static_cast<int>(m.px(20.0)), my = static_cast<int>(m.py(20.0));
  CHECK(a.image.at(mx, my) == kBlack);
  CHECK(b.image.at(mx, my) == kBlack);
  CHECK(a.image.at(layout.plot.x - 1, layout.plot.y + 10) == kBlack);  // same axes frame
  CHECK(b.image.at(layout.plot.x - 1, layout.plot.y + 10) == kBlack);
  const auto state = load_frame_state(frame_state_path(dir));
  REQUIRE(state);
  CHECK(state->view.as_array() == view.as_array());
}

TEST_CASE("a resumed run reuses view.json, a fresh one fits its own", "[writer]") {
  const auto dir = test::scratch_dir("writer_resume");
  const FrameData small = test::synthetic_drop(10, 1.0, 0.0, 0);
  const FrameData big = test::synthetic_drop(30, 1.0, 50.0, 10000);
  ViewBox fitted;
  {
    FrameWriter writer(small_options(), dir);
    writer.write(small, 0);
    fitted = writer.spec()->view;
  }
  {
    FrameWriter resumed(small_options(), dir);  // continues after step 0
    resumed.write(big, 10);
    CHECK(resumed.spec()->view.as_array() == fitted.as_array());
  }
  {
    FrameWriter fresh(small_options(), dir);  // starts again at step 0 with a bigger drop
    FrameData again = big;
    again.step = 0;
    fresh.write(again, 0);
    CHECK(fresh.spec()->view.width() > fitted.width() * 2);
  }
}

TEST_CASE("configured view and limits win; field limits persist by field", "[writer]") {
  const auto dir = test::scratch_dir("writer_configured");
  FrameOptions o = small_options();
  o.style = "field";
  o.view = std::array<double, 4>{-20, 20, -10, 10};
  FrameWriter writer(o, dir);
  const auto path = writer.write(test::synthetic_drop(12, 1.0, 1.0, 200), 3);
  CHECK(path.filename() == "frame_00003.png");
  CHECK(writer.spec()->view.as_array() == std::array<double, 4>{-20, 20, -10, 10});
  const PngFile png = read_png(path);
  CHECK(png.text.at("Style") == "field density viridis");
  CHECK(png.text.count("Limits") == 1);
  const auto state = load_frame_state(frame_state_path(dir));
  REQUIRE(state);
  CHECK(state->limits.count("density") == 1);
  CHECK(state->limits.at("density")[0] == Approx(0.91).margin(0.01));
  CHECK(state->limits.at("density")[1] == Approx(1.2).margin(0.01));
}

TEST_CASE("bad options fail when the writer is made, not at the first frame", "[writer]") {
  FrameOptions o = small_options();
  o.colormap = "jet";
  CHECK_THROWS_WITH(FrameWriter(o, "unused"), Catch::StartsWith("output.frame.colormap"));
  o = small_options();
  o.width = 100000;
  CHECK_THROWS_WITH(FrameWriter(o, "unused"), Catch::StartsWith("output.frame.width"));
}

TEST_CASE("3-D frames: the camera is fitted once, saved and reused when resuming", "[writer]") {
  const auto dir = test::scratch_dir("writer_3d");
  FrameOptions options = small_options();
  options.view3d = "lit";
  const FrameData first = test::synthetic_ball(8, 1.0, 0.0, 0);
  {
    FrameWriter writer(options, dir);
    writer.write(first, 0);
    REQUIRE(writer.spec());
    CHECK(writer.spec()->view3d == View3d::Lit);
    CHECK(writer.spec()->camera.azimuth_deg == Approx(35));
  }
  const auto state = load_frame_state(dir / "view.json");
  REQUIRE(state);
  REQUIRE(state->camera);
  CHECK((*state->camera)[3] > 0);
  const PngFile a = read_png(dir / "frame_00000.png");
  CHECK(a.text.at("View3d") == "lit");
  // A resumed run (later step) with a stretched drop keeps the saved camera.
  FrameWriter resumed(options, dir);
  resumed.write(test::synthetic_ball(8, 1.5, 10.0, 2000), 1);
  CHECK(resumed.spec()->camera.distance == Approx((*state->camera)[3]));
  CHECK(read_png(dir / "frame_00001.png").text.at("Camera") == a.text.at("Camera"));
  // The slice records its slab.
  options.view3d = "auto";
  FrameWriter slice(options, test::scratch_dir("writer_3d_slice"));
  CHECK(read_png(slice.write(first, 0)).text.at("Slice") == "0 0.75");
}
