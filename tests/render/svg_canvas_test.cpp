// SVG output: the document parses as XML (expat), holds exactly the text the PNG of the same
// layout holds, draws the same discs, embeds lit views as decodable PNG, and has the physical
// size of its resolution.
#include "render/svg_canvas.h"

#include "render/frame_painter.h"
#include "render/osmesa_renderer.h"
#include "render/png_io.h"
#include "render/run_plots.h"
#include "render/sheet.h"
#include "support.h"

#include <catch2/catch.hpp>
#include <expat.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

using namespace sphdrop;
using namespace sphdrop::render;

namespace {

/// What the test reads back from an SVG document with a real XML parser.
struct Parsed {
  bool ok = false;
  std::string error;
  std::string root;
  std::map<std::string, std::string> root_attributes;
  std::vector<std::string> texts;  // character data of each <text>, in order
  std::map<std::string, int> elements;
  std::vector<std::string> image_hrefs;
  int filled_circles = 0;                // circles whose own or inherited fill is not "none"
  std::vector<std::string> fills{"black"};  // inherited fill, one per open element
  int depth_in_text = 0;
};

Parsed parse_svg(const std::string& document) {
  Parsed p;
  XML_Parser parser = XML_ParserCreate("UTF-8");
  XML_SetUserData(parser, &p);
  XML_SetElementHandler(
      parser,
      [](void* data, const XML_Char* name, const XML_Char** attributes) {
        auto& q = *static_cast<Parsed*>(data);
        const std::string element = name;
        if (q.root.empty()) {
          q.root = element;
          for (int i = 0; attributes[i]; i += 2) q.root_attributes[attributes[i]] = attributes[i + 1];
        }
        ++q.elements[element];
        if (element == "text") {
          q.texts.emplace_back();
          ++q.depth_in_text;
        }
        std::string fill = q.fills.back();
        for (int i = 0; attributes[i]; i += 2) {
          const std::string key = attributes[i];
          if (key == "fill") fill = attributes[i + 1];
          if (element == "image" && key == "xlink:href") q.image_hrefs.push_back(attributes[i + 1]);
        }
        q.fills.push_back(fill);
        if (element == "circle" && fill != "none") ++q.filled_circles;
      },
      [](void* data, const XML_Char* name) {
        auto& q = *static_cast<Parsed*>(data);
        q.fills.pop_back();
        if (std::string(name) == "text") --q.depth_in_text;
      });
  XML_SetCharacterDataHandler(parser, [](void* data, const XML_Char* s, int length) {
    auto& q = *static_cast<Parsed*>(data);
    if (q.depth_in_text > 0) q.texts.back().append(s, static_cast<size_t>(length));
  });
  p.ok = XML_Parse(parser, document.data(), static_cast<int>(document.size()), 1) == XML_STATUS_OK;
  if (!p.ok) p.error = XML_ErrorString(XML_GetErrorCode(parser));
  XML_ParserFree(parser);
  return p;
}

std::vector<std::uint8_t> from_base64(const std::string& text) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::vector<std::uint8_t> out;
  int bits = 0, buffer = 0;
  for (char c : text) {
    const int v = value(c);
    if (v < 0) continue;
    buffer = (buffer << 6) | v;
    bits += 6;
    if (bits >= 8) out.push_back(static_cast<std::uint8_t>((buffer >> (bits -= 8)) & 0xFF));
  }
  return out;
}

config::json kernel(double d, double k, double eps, int dimension = 2) {
  config::json j = {{"kernel", {{"dilation", d}, {"adke", {{"k", k}, {"sensitivity", eps}}}}}};
  if (dimension == 3) {
    j["dimension"] = 3;
    j["initial"] = {{"lattice", {6, 6, 6}}};
  }
  return j;
}

}  // namespace

TEST_CASE("escaping and base64 are exact", "[svg]") {
  CHECK(xml_escape("a<b & \"c\" > 'd'") == "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos;");
  CHECK(base64({}) == "");
  CHECK(base64({'f'}) == "Zg==");
  CHECK(base64({'f', 'o'}) == "Zm8=");
  CHECK(base64({'f', 'o', 'o', 'b', 'a', 'r'}) == "Zm9vYmFy");
}

TEST_CASE("a sheet's SVG parses and holds the same text as its PNG", "[svg]") {
  const auto root = test::scratch_dir("svg_sheet");
  SheetRequest request;
  for (int i = 0; i < 2; ++i) {
    const auto dir = root / ("run" + std::to_string(i));
    test::write_synthetic_run(dir, kernel(3 + i, 0.9, 0.6), 3, 30.0);
    request.runs.push_back(dir);
  }
  request.panel_px = 300;
  request.overrides = {"output.frame.style=field", "output.frame.overlay.ellipse=true",
                       "output.frame.overlay.interface=true"};  // its legend holds "<"
  const SheetPlan plan = plan_sheet(request);
  OsmesaRenderer renderer;
  Font font;
  const SheetGrid grid = plan_grid(plan);
  Image image(grid.width, grid.height);
  RasterCanvas raster(image, font);
  compose_sheet(raster, renderer, plan);
  SvgCanvas svg(font, grid.width, grid.height, 300.0);
  compose_sheet(svg, renderer, plan);

  const Parsed doc = parse_svg(svg.document());
  INFO(doc.error);
  REQUIRE(doc.ok);
  CHECK(doc.root == "svg");
  CHECK(doc.texts == raster.texts());
  // The texts a reader looks for are among them: letters, captions, times, tick labels.
  for (const char* expected : {"(a)", "(b)", "D = 3, k = 0.9, \u03B5 = 0.6", "D = 4, k = 0.9, \u03B5 = 0.6",
                               "t = 30.0", "density \u03C1", "x", "y"})
    CHECK(std::count(doc.texts.begin(), doc.texts.end(), expected) >= 1);
  // One <circle> per disc drawn, the same discs the PNG's scenes hold.
  size_t discs = 0;
  for (const auto& panel : plan.panels) discs += panel.frame.size();
  CHECK(doc.filled_circles == static_cast<int>(discs));
  CHECK(doc.elements.at("circle") > doc.filled_circles);  // and the interface rings
  // Physical size from the resolution: width_px / 300 inches.
  const std::string width = doc.root_attributes.at("width");
  REQUIRE(width.size() > 2);
  CHECK(width.substr(width.size() - 2) == "mm");
  CHECK(std::stod(width) == Approx(grid.width / 300.0 * 25.4).margin(0.01));
  CHECK(doc.root_attributes.at("viewBox") ==
        "0 0 " + std::to_string(grid.width) + " " + std::to_string(grid.height));
}

TEST_CASE("a lit view goes into the SVG as a PNG that decodes to the raster's pixels", "[svg]") {
  FrameData f;
  f.dimension = 3;
  f.x = {0, 1}, f.y = {0, 0}, f.z = {0, -1};
  FrameSpec spec;
  spec.width = spec.height = 300;
  spec.view = {-3, 3, -3, 3};
  spec.radius = 0.8;
  spec.view3d = View3d::Lit;
  spec.camera.distance = 12;
  OsmesaRenderer renderer;
  Font font;
  SvgCanvas svg(font, 300, 300);
  paint_frame(svg, renderer, spec, f);
  const Parsed doc = parse_svg(svg.document());
  REQUIRE(doc.ok);
  REQUIRE(doc.image_hrefs.size() == 1);
  const std::string prefix = "data:image/png;base64,";
  REQUIRE(doc.image_hrefs[0].rfind(prefix, 0) == 0);
  const PngFile embedded = decode_png(from_base64(doc.image_hrefs[0].substr(prefix.size())));
  const FrameLayout layout = layout_frame(300, 300, spec.view, false);
  const Image raster = paint_frame(renderer, font, spec, f);
  REQUIRE(embedded.image.width() == layout.plot.w);
  // The embedded view is the raster frame's plot area, pixel for pixel, apart from what is
  // drawn over it (frame line, triad, note), so compare the middle.
  int differing = 0;
  for (int y = layout.plot.h / 4; y < 3 * layout.plot.h / 4; ++y)
    for (int x = layout.plot.w / 4; x < 3 * layout.plot.w / 4; ++x)
      differing += embedded.image.at(x, y) != raster.at(layout.plot.x + x, layout.plot.y + y);
  CHECK(differing == 0);
  CHECK(doc.texts == std::vector<std::string>(svg.texts()));
}

TEST_CASE("the plots' SVG versions parse and carry the PNG's text", "[svg]") {
  const auto dir = test::scratch_dir("svg_plots");
  test::write_synthetic_run(dir, config::json::object(), 2, 100.0);
  Font font;
  PlotOutput output;
  output.svg = true;
  output.width_mm = 85;
  const auto files = write_run_plots(dir, font, output);
  REQUIRE(files.size() == 4);
  for (const char* stem : {"energy", "shape"}) {
    INFO(stem);
    std::ifstream in(dir / (std::string(stem) + ".svg"));
    std::stringstream text;
    text << in.rdbuf();
    const Parsed doc = parse_svg(text.str());
    REQUIRE(doc.ok);
    // Draw the same plot on a raster canvas: the same strings in the same order.
    const EnergyTable table = EnergyTable::read(dir / "energy.csv");
    const PlotSize size = physical_plot_size(85, 300, std::string(stem) == "energy" ? 1.0 : 0.5);
    Image image(size.width, size.height);
    RasterCanvas raster(image, font);
    if (std::string(stem) == "energy") energy_plot(raster, table, size, "svg_plots");
    else shape_plot(raster, table, size, "svg_plots");
    CHECK(doc.texts == raster.texts());
    CHECK(std::stod(doc.root_attributes.at("width")) == Approx(85).margin(25.4 / 300));  // a pixel
    // The PNG carries the same resolution.
    CHECK(read_png(dir / (std::string(stem) + ".png")).dpi == Approx(300).epsilon(0.001));
  }
}
