// Figure sheets: captions from the kernel settings, the fig1 2x2 grid, fig2 snapshot choice.
#include "render/sheet.h"

#include "render/osmesa_renderer.h"
#include "render/png_io.h"
#include "support.h"

#include <catch2/catch.hpp>

#include <cmath>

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

TEST_CASE("panels are lettered a, b, c ... and fig2 panels carry the kernel caption", "[sheet]") {
  CHECK(panel_letter(0) == "a");
  CHECK(panel_letter(25) == "z");
  CHECK(panel_letter(26) == "aa");
  const auto root = test::scratch_dir("sheet_letters");
  test::write_synthetic_run(root / "run", kernel(3, 0.9, 0.6), 4, 30.0);
  SheetRequest request;
  request.runs = {root / "run"};
  request.layout = SheetLayout::Fig2;
  request.panel_px = 200;
  const SheetPlan plan = plan_sheet(request);
  REQUIRE(plan.panels.size() == 4);
  CHECK(plan.panels[0].titles.letter == "a");
  CHECK(plan.panels[3].titles.letter == "d");
  CHECK(plan.panels[2].titles.right == "D = 3, k = 0.9, \u03B5 = 0.6");
  request.letters = false;
  CHECK(plan_sheet(request).panels[0].titles.letter.empty());
}

TEST_CASE("3-D runs get a slice and a lit panel per snapshot", "[sheet]") {
  const auto root = test::scratch_dir("sheet_3d");
  const config::json ball = {{"dimension", 3}, {"initial", {{"lattice", {8, 8, 8}}}}};
  test::write_synthetic_run(root / "a", ball, 3, 20.0);
  test::write_synthetic_run(root / "b", ball, 3, 20.0);
  SheetRequest request;
  request.runs = {root / "a", root / "b"};
  request.panel_px = 200;
  const SheetPlan fig1 = plan_sheet(request);
  REQUIRE(fig1.panels.size() == 4);
  CHECK(fig1.columns == 2);  // one run a row: its slice, its lit view
  CHECK(fig1.panels[0].spec.view3d == View3d::Slice);
  CHECK(fig1.panels[1].spec.view3d == View3d::Lit);
  CHECK(fig1.panels[2].spec.view3d == View3d::Slice);
  CHECK(fig1.panels[1].spec.camera.distance == Approx(fig1.panels[3].spec.camera.distance));
  // fig2: the slices in the first row, the lit views under them.
  request.runs = {root / "a"};
  request.layout = SheetLayout::Fig2;
  request.times = {0, 20};
  const SheetPlan fig2 = plan_sheet(request);
  REQUIRE(fig2.panels.size() == 4);
  CHECK(fig2.columns == 2);
  CHECK(fig2.panels[1].spec.view3d == View3d::Slice);
  CHECK(fig2.panels[2].spec.view3d == View3d::Lit);
  CHECK(fig2.panels[3].frame.time == Approx(20.0));
  // An explicit view gives one panel per snapshot.
  request.overrides = {"output.frame.view3d=half_cut"};
  const SheetPlan cut = plan_sheet(request);
  REQUIRE(cut.panels.size() == 2);
  CHECK(cut.panels[0].spec.view3d == View3d::HalfCut);
  write_sheet(request, root / "cut.png");
  CHECK(read_png(root / "cut.png").image.width() == 2 * 200 + 3 * 5);
}

TEST_CASE("a sheet sized in millimetres: its width, 7 pt text and the resolution in the file", "[sheet]") {
  const auto root = test::scratch_dir("sheet_mm");
  for (int i = 0; i < 2; ++i) test::write_synthetic_run(root / std::to_string(i), kernel(3, 0.9, 0.6), 2, 10.0);
  SheetRequest request;
  request.runs = {root / "0", root / "1"};
  request.width_mm = 170;
  request.dpi = 300;
  const SheetPlan plan = plan_sheet(request);
  CHECK(plan.panels[0].spec.font_px == 29);  // 7 pt at 300 dpi
  const SheetGrid grid = plan_grid(plan);
  CHECK(grid.width == static_cast<int>(std::lround(170 / 25.4 * 300)));
  write_sheet(request, root / "sheet.png");
  const PngFile png = read_png(root / "sheet.png");
  CHECK(png.dpi == Approx(300).epsilon(1e-3));
  CHECK(png.image.width() == grid.width);
  request.dpi = 10;
  CHECK_THROWS_WITH(plan_sheet(request), Catch::StartsWith("--dpi"));
  request.dpi = 300;
  request.width_mm = 5000;
  CHECK_THROWS_WITH(plan_sheet(request), Catch::StartsWith("--width-mm"));
}

TEST_CASE("the grid places up to six panels with equal gaps", "[sheet]") {
  for (int n = 1; n <= 6; ++n) {
    const SheetGrid g = sheet_grid(static_cast<size_t>(n), 3, 200);
    REQUIRE(g.cells.size() == static_cast<size_t>(n));
    CHECK(g.cells[0].x == 5);
    CHECK(g.cells[0].y == 5);
    CHECK(g.width == std::min(n, 3) * 205 + 5);
    CHECK(g.height == ((n + 2) / 3) * 205 + 5);
    for (const PixelRect& c : g.cells) {
      CHECK(c.right() <= g.width - 5);
      CHECK(c.bottom() <= g.height - 5);
    }
  }
  CHECK(sheet_grid(2, 2, panel_for_width(1000, 2)).width <= 1000);
  CHECK(sheet_grid(2, 2, panel_for_width(1000, 2) + 1).width > 1000);
}
