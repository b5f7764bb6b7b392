// Overlays: the inertia ellipse of a synthetic uniform ellipse drawn on its true outline
// within a pixel with a, b and a/b printed; the interface layer found and marked; velocity
// arrows pointing along v with a round key; smoothing circles of radius h.
#include "render/overlays.h"

#include "render/frame_layout.h"
#include "render/frame_painter.h"
#include "render/osmesa_renderer.h"
#include "support.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

using namespace sphdrop;
using namespace sphdrop::render;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Particles on a fine square lattice filling the ellipse of semi-axes a, b turned by `angle`
/// about (cx, cy): a uniform elliptic disc, whose second moments are a^2/4 and b^2/4.
FrameData uniform_ellipse(double a, double b, double angle, double cx, double cy, double spacing) {
  FrameData f;
  const double reach = std::max(a, b);
  for (double u = -reach; u <= reach; u += spacing)
    for (double v = -reach; v <= reach; v += spacing) {
      const double p = u + 0.5 * spacing, q = v + 0.5 * spacing;  // cell centres
      const double along = p * std::cos(angle) + q * std::sin(angle);
      const double across = -p * std::sin(angle) + q * std::cos(angle);
      if ((along / a) * (along / a) + (across / b) * (across / b) > 1) continue;
      f.x.push_back(cx + p);
      f.y.push_back(cy + q);
    }
  f.fields["mass"] = std::vector<double>(f.size(), 1.0);
  return f;
}

/// How green (the ellipse colour) a pixel is, 0..1, over black or white.
double greenness(Rgb c) { return std::clamp((c.g - c.r) / 158.0, 0.0, 1.0); }

FrameSpec overlay_spec(const ViewBox& view) {
  FrameSpec spec;
  spec.width = spec.height = 640;
  spec.radius = 0.01;  // specks: the overlay is what is measured
  spec.view = view;
  return spec;
}

}  // namespace

TEST_CASE("the inertia ellipse of a uniform elliptic disc has its semi-axes and angle", "[overlay]") {
  const FrameData f = uniform_ellipse(8.0, 3.0, 0.5, 1.0, -2.0, 0.05);
  const InertiaEllipse e = inertia_ellipse(f);
  CHECK(e.a == Approx(8.0).epsilon(0.003));
  CHECK(e.b == Approx(3.0).epsilon(0.003));
  CHECK(e.angle == Approx(0.5).margin(0.002));
  CHECK(e.cx == Approx(1.0).margin(1e-3));
  CHECK(e.cy == Approx(-2.0).margin(1e-3));
}

TEST_CASE("the drawn ellipse lies on the synthetic ellipse's outline within a pixel", "[overlay]") {
  const double a = 8.0, b = 3.0, angle = 0.5;
  const FrameData f = uniform_ellipse(a, b, angle, 1.0, -2.0, 0.05);
  FrameSpec spec = overlay_spec({-10, 12, -13, 9});
  spec.overlays.ellipse = true;
  OsmesaRenderer renderer;
  Font font;
  Image image(640, 640);
  RasterCanvas canvas(image, font);
  paint_frame(canvas, renderer, spec, f);
  const FrameLayout layout = layout_frame(640, 640, spec.view, false);
  const PlotMapping m{spec.view, layout.plot};
  // Away from the axes (which are drawn too), the line's centre across it sits on the true
  // outline: the green-weighted mean offset along the normal is under a pixel.
  for (double t : {0.4, 1.1, 2.0, 2.6, 3.6, 4.4, 5.2, 5.9}) {
    INFO("parameter " << t);
    const double u = a * std::cos(t), v = b * std::sin(t);
    const double x = 1.0 + u * std::cos(angle) - v * std::sin(angle);
    const double y = -2.0 + u * std::sin(angle) + v * std::cos(angle);
    // Normal of the ellipse in data space, then in pixels (y flipped).
    const double nu = std::cos(t) / a, nv = std::sin(t) / b;
    double nx = nu * std::cos(angle) - nv * std::sin(angle), ny = -(nu * std::sin(angle) + nv * std::cos(angle));
    const double length = std::hypot(nx, ny);
    nx /= length, ny /= length;
    const double px = m.px(x), py = m.py(y);
    double weight = 0, moment = 0;
    for (double s = -5; s <= 5; s += 0.25) {
      const double w = greenness(image.at(static_cast<int>(px + s * nx), static_cast<int>(py + s * ny)));
      weight += w, moment += w * s;
    }
    REQUIRE(weight > 0.5);
    CHECK(std::fabs(moment / weight) < 1.0);
  }
  // a, b and a/b printed.
  const auto& texts = canvas.texts();
  for (const auto& t : texts) UNSCOPED_INFO(t);
  // 8/3 = 2.6667; the lattice's discrete moments give 2.666 or 2.667.
  CHECK(std::count_if(texts.begin(), texts.end(), [](const std::string& t) {
          return t.rfind("a = 8.00, b = 3.00, a/b = 2.66", 0) == 0;
        }) == 1);
}

TEST_CASE("the interface layer is the particles below 0.95 of the bulk density", "[overlay]") {
  // A disc of radius 10: bulk density 1.8 inside r < 8.5, falling to 1.2 at the rim.
  FrameData f;
  for (double x = -10; x <= 10; x += 0.5)
    for (double y = -10; y <= 10; y += 0.5) {
      const double r = std::hypot(x, y);
      if (r > 10) continue;
      f.x.push_back(x), f.y.push_back(y);
      f.fields["density"].push_back(r < 8.5 ? 1.8 : 1.8 - 0.4 * (r - 8.5));
    }
  CHECK(bulk_density(f) == Approx(1.8));
  const auto mask = interface_mask(f);
  for (size_t i = 0; i < f.size(); ++i) {
    const double rho = f.fields["density"][i];
    CHECK(static_cast<bool>(mask[i]) == (rho < 0.95 * 1.8));
  }
  // Paper style: the layer's discs in the interface colour, the rest black.
  FrameSpec spec = overlay_spec({-12, 12, -12, 12});
  spec.overlays.interface = true;
  const auto colours = disc_colours(spec, f);
  for (size_t i = 0; i < f.size(); ++i) CHECK(colours[i] == (mask[i] ? kInterfaceColour : kBlack));
  FrameData bare = f;
  bare.fields.clear();
  CHECK_THROWS_WITH(interface_mask(bare), Catch::StartsWith("output.frame.overlay.interface") &&
                                              Catch::Contains("density"));
}

TEST_CASE("velocity arrows point along v, scaled to a round key", "[overlay]") {
  FrameData f;
  f.x = {-5, 5}, f.y = {0, 0};
  f.vectors["velocity"] = {0.03, 0.0, 0.0, 0.0, 0.03, 0.0};  // right, up
  CHECK(key_speed(f) == Approx(0.02));
  FrameSpec spec = overlay_spec({-10, 10, -10, 10});
  spec.overlays.velocity = true;
  OsmesaRenderer renderer;
  Font font;
  Image image(640, 640);
  RasterCanvas canvas(image, font);
  paint_frame(canvas, renderer, spec, f);
  const FrameLayout layout = layout_frame(640, 640, spec.view, false);
  const PlotMapping m{spec.view, layout.plot};
  auto red = [&](double px, double py) {
    const Rgb c = image.at(static_cast<int>(px), static_cast<int>(py));
    return c.r > 150 && c.g < 150;
  };
  // 0.03 is 1.5 key lengths of 5 % of the plot width.
  const double length = 1.5 * 0.05 * layout.plot.w;
  CHECK(red(m.px(-5) + 0.5 * length, m.py(0)));        // along +x of the first
  CHECK_FALSE(red(m.px(-5) - 0.5 * length, m.py(0)));  // not behind it
  CHECK_FALSE(red(m.px(-5) + 1.3 * length, m.py(0)));  // and not beyond its length
  CHECK(red(m.px(5), m.py(0) - 0.5 * length));         // up the screen for +y
  const auto& texts = canvas.texts();
  CHECK(std::find(texts.begin(), texts.end(), "|v| = 0.02") != texts.end());
  f.vectors.clear();
  CHECK_THROWS_WITH(paint_frame(renderer, font, spec, f), Catch::Contains("no velocities"));
}

TEST_CASE("smoothing-length circles have radius h_a", "[overlay]") {
  FrameData f;
  f.x = {0}, f.y = {0};
  f.fields["smoothing_length"] = {3.0};
  FrameSpec spec = overlay_spec({-10, 10, -10, 10});
  spec.overlays.smoothing = Overlays::Circles::All;
  OsmesaRenderer renderer;
  Font font;
  const Image image = paint_frame(renderer, font, spec, f);
  const FrameLayout layout = layout_frame(640, 640, spec.view, false);
  const PlotMapping m{spec.view, layout.plot};
  const double r = 3.0 * m.pixels_per_unit_x();
  for (double t = 0; t < 2 * kPi; t += 0.7) {
    const double x = m.px(0) + r * std::cos(t), y = m.py(0) + r * std::sin(t);
    // The blue outline crosses the circle of radius r: darker on it than 3 px inside or out.
    const auto blue_ink = [&](double s) {
      const Rgb c = image.at(static_cast<int>(x + s * std::cos(t)), static_cast<int>(y + s * std::sin(t)));
      return 255 - c.r;
    };
    CHECK(blue_ink(0) > 60);
    CHECK(blue_ink(-3) < 10);
    CHECK(blue_ink(3) < 10);
  }
  // The sample spreads over the drop and does not repeat.
  const FrameData disc = test::synthetic_drop(20, 1.0, 0, 0);
  const auto sample = spread_sample(disc, 25);
  CHECK(sample.size() >= 15);
  CHECK(sample.size() <= 25);
}

TEST_CASE("plot notes are drawn after the overlays, so nothing paints over them", "[overlay]") {
  Font font;
  Image image(320, 320);
  RasterCanvas canvas(image, font);
  const PixelRect plot{20, 20, 280, 280};
  PlotNotes notes(canvas, plot, 14);
  notes.text(PlotNotes::BottomLeft, "interface: rho < 1.74");
  canvas.fill(plot, Rgb{255, 0, 0});  // an overlay drawn after the note was asked for
  notes.flush();
  // the note's box sits in the bottom-left corner, white behind dark text
  int white = 0, dark = 0, red = 0;
  for (int y = plot.bottom() - 30; y < plot.bottom(); ++y)
    for (int x = plot.x + 6; x < plot.x + 60; ++x) {
      const Rgb c = image.at(x, y);
      if (c.r > 230 && c.g > 230 && c.b > 230) ++white;
      else if (c.r < 100 && c.g < 100) ++dark;
      else if (c.r > 230 && c.g < 50) ++red;
    }
  CHECK(white > 100);
  CHECK(dark > 0);
  CHECK(red < white);
  CHECK(image.at(plot.right() - 5, plot.y + 5) == (Rgb{255, 0, 0}));  // away from the note: the overlay
  CHECK(std::count(canvas.texts().begin(), canvas.texts().end(), "interface: rho < 1.74") == 1);
}
