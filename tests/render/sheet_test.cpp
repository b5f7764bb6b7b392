// Figure sheets: captions from the kernel settings, the fig1 2x2 grid, fig2 snapshot choice.
#include "render/sheet.h"

#include "render/osmesa_renderer.h"
#include "render/png_io.h"
#include "support.h"

#include <catch2/catch.hpp>

using namespace sphdrop;
using namespace sphdrop::render;

namespace {
config::json kernel(double d, double k, double eps) {
  return {{"kernel", {{"dilation", d}, {"adke", {{"k", k}, {"sensitivity", eps}}}}}};
}
}  // namespace

TEST_CASE("captions read D, k and epsilon from the configuration", "[sheet]") {
  CHECK(kernel_caption(config::normalise(kernel(3, 0.9, 0.6))) == "D = 3, k = 0.9, \u03B5 = 0.6");
  CHECK(kernel_caption(config::normalise(kernel(2.25, 1, 0))) == "D = 2.25, k = 1, \u03B5 = 0");
  auto inverted = kernel(3, 0.9, 0.6);
  inverted["kernel"]["adke"]["sign"] = "inverted";
  CHECK(kernel_caption(config::normalise(inverted)) == "D = 3, k = 0.9, \u03B5 = 0.6 (inverted sign)");
  CHECK_THROWS_WITH(kernel_caption(config::json::object()), Catch::Contains("/kernel/dilation"));
}

TEST_CASE("fig1: four runs in a 2x2 grid of their final snapshots, captioned", "[sheet]") {
  const auto root = test::scratch_dir("sheet_fig1");
  SheetRequest request;
  const double settings[4][3] = {{3, 0.9, 0.6}, {3, 1.0, 0.0}, {2, 0.9, 0.6}, {4, 0.8, 0.3}};
  for (int i = 0; i < 4; ++i) {
    const auto dir = root / ("run" + std::to_string(i));
    test::write_synthetic_run(dir, kernel(settings[i][0], settings[i][1], settings[i][2]), 3, 30.0 + i);
    request.runs.push_back(dir);
  }
  request.panel_px = 200;
  const SheetPlan plan = plan_sheet(request);
  REQUIRE(plan.panels.size() == 4);
  CHECK(plan.columns == 2);
  CHECK(plan.panels[0].titles.left == "D = 3, k = 0.9, \u03B5 = 0.6");
  CHECK(plan.panels[3].titles.left == "D = 4, k = 0.8, \u03B5 = 0.3");
  CHECK(plan.panels[2].frame.time == Approx(32.0));  // the final snapshot
  CHECK(plan.panels[2].titles.right == "t = 32.0");
  for (const auto& p : plan.panels) CHECK(p.spec.view.as_array() == plan.panels[0].spec.view.as_array());
  write_sheet(request, root / "fig1.png");
  const PngFile sheet = read_png(root / "fig1.png");
  const int gap = 200 / 40;
  CHECK(sheet.image.width() == 2 * 200 + 3 * gap);
  CHECK(sheet.image.height() == 2 * 200 + 3 * gap);
  // Every panel has ink (drop, axes, caption); the gaps between panels are white.
  for (int row = 0; row < 2; ++row)
    for (int column = 0; column < 2; ++column)
      CHECK(test::ink(sheet.image, {gap + column * (200 + gap), gap + row * (200 + gap), 200, 200}, kWhite).count > 500);
  CHECK(test::ink(sheet.image, {200 + gap, 0, gap, sheet.image.height()}, kWhite).count == 0);
  CHECK(sheet.text.at("Title") == "sheet fig1");
}

TEST_CASE("fig2: the snapshots nearest the requested times, labelled with their times", "[sheet]") {
  const auto root = test::scratch_dir("sheet_fig2");
  test::write_synthetic_run(root / "run", kernel(3, 1, 0), 9, 80.0);  // t = 0, 10, ..., 80
  SheetRequest request;
  request.runs = {root / "run"};
  request.layout = SheetLayout::Fig2;
  request.times = {0, 21, 39, 200};
  request.panel_px = 150;
  const SheetPlan plan = plan_sheet(request);
  REQUIRE(plan.panels.size() == 4);
  CHECK(plan.panels[1].frame.time == Approx(20.0));
  CHECK(plan.panels[2].frame.time == Approx(40.0));
  CHECK(plan.panels[3].frame.time == Approx(80.0));
  CHECK(plan.panels[1].titles.left == "t = 20.0");
  CHECK(plan.columns == 2);
  request.times.clear();
  CHECK(plan_sheet(request).panels.size() == 6);
  OsmesaRenderer renderer;
  Font font;
  request.columns = 3;
  const Image row = compose_sheet(renderer, font, plan_sheet(request));
  CHECK(row.width() > row.height());
}

TEST_CASE("bad sheet requests name the option", "[sheet]") {
  const auto root = test::scratch_dir("sheet_bad");
  test::write_synthetic_run(root / "a", config::json::object(), 2, 10.0);
  SheetRequest request;
  request.runs = {root / "a", root / "a"};
  request.layout = SheetLayout::Fig2;
  CHECK_THROWS_WITH(plan_sheet(request), Catch::StartsWith("--layout fig2"));
  request = SheetRequest{};
  request.runs = {root / "a"};
  request.times = {1.0};
  CHECK_THROWS_WITH(plan_sheet(request), Catch::StartsWith("--times"));
  request.times.clear();
  request.panel_px = 10;
  CHECK_THROWS_WITH(plan_sheet(request), Catch::StartsWith("--panel"));
  request.panel_px = 200;
  request.overrides = {"output.frame.colormap=jet"};
  CHECK_THROWS_WITH(plan_sheet(request), Catch::Contains("/output/frame/colormap"));
  request.overrides.clear();
  request.runs = {root / "missing"};
  CHECK_THROWS_WITH(plan_sheet(request), Catch::Contains("missing"));
}
