// What 3-D views select: the slab of a slice (exactly the particles with |z - z0| < half
// width, z0 measured from the centre of mass), the centre of mass, subsets keeping every
// field, and the fitted camera.
#include "render/view3d.h"

#include "render/frame_layout.h"
#include "render/frame_painter.h"
#include "render/osmesa_renderer.h"
#include "support.h"

#include <catch2/catch.hpp>

#include <random>

using namespace sphdrop;
using namespace sphdrop::render;

namespace {

/// `n` particles scattered in a 20 x 20 x 10 box around (1, -2, 3), with distinct fields.
FrameData scattered(int n, unsigned seed) {
  FrameData f;
  f.dimension = 3;
  f.time = 5.0;
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> xy(-10, 10), z(-5, 5), m(0.5, 2.0);
  for (int i = 0; i < n; ++i) {
    f.x.push_back(1 + xy(random));
    f.y.push_back(-2 + xy(random));
    f.z.push_back(3 + z(random));
    f.vectors["velocity"].insert(f.vectors["velocity"].end(), {1.0 * i, -1.0 * i, 2.0 * i});
    f.fields["density"].push_back(1.0 + i);
    f.fields["mass"].push_back(m(random));
  }
  return f;
}

}  // namespace

TEST_CASE("the centre of mass weighs by mass", "[view3d]") {
  FrameData f;
  f.dimension = 3;
  f.x = {0, 3}, f.y = {0, 0}, f.z = {0, 6};
  CHECK(centre_of_mass(f).x == Approx(1.5));
  f.fields["mass"] = {2.0, 1.0};
  const Vec3 c = centre_of_mass(f);
  CHECK(c.x == Approx(1.0));
  CHECK(c.z == Approx(2.0));
  CHECK_THROWS_WITH(centre_of_mass(FrameData{}), Catch::Contains("no finite particle"));
}

TEST_CASE("a slab holds exactly the particles with |z - z0| < half width", "[view3d]") {
  const FrameData f = scattered(500, 3);
  const double z0 = 2.6, half = 1.1;
  const auto keep = slab_indices(f, z0, half);
  std::vector<size_t> expected;
  for (size_t i = 0; i < f.size(); ++i)
    if (z0 - half < f.z[i] && f.z[i] < z0 + half) expected.push_back(i);
  CHECK(keep == expected);
  CHECK(expected.size() > 50);
  // The subset carries every per-particle array along.
  const FrameData s = subset(f, keep);
  REQUIRE(s.size() == keep.size());
  for (size_t k = 0; k < keep.size(); ++k) {
    CHECK(s.z[k] == f.z[keep[k]]);
    CHECK(s.vectors.at("velocity")[3 * k + 2] == f.vectors.at("velocity")[3 * keep[k] + 2]);
    CHECK(s.fields.at("density")[k] == f.fields.at("density")[keep[k]]);
  }
  FrameData flat = f;
  flat.z.clear();
  CHECK_THROWS_WITH(slab_indices(flat, 0, 1), Catch::Contains("0 z positions for 500 particles"));
}

TEST_CASE("the slice frame draws the slab's particles and no others", "[view3d]") {
  const FrameData f = scattered(400, 11);
  // z0 = the mass-weighted mean z plus the offset, computed here independently.
  double mz = 0, total = 0;
  for (size_t i = 0; i < f.size(); ++i) mz += f.fields.at("mass")[i] * f.z[i], total += f.fields.at("mass")[i];
  FrameSpec spec;
  spec.width = spec.height = 700;
  spec.radius = 0.12;
  spec.view = {-10, 12, -13, 9};
  spec.view3d = View3d::Slice;
  spec.slice_offset = 0.8;
  spec.slice_half_width = 1.3;
  const double z0 = mz / total + 0.8;
  std::vector<bool> in_slab(f.size());
  for (size_t i = 0; i < f.size(); ++i) in_slab[i] = std::fabs(f.z[i] - z0) < 1.3;
  CHECK(drawn_particles(spec, f).size() == static_cast<size_t>(std::count(in_slab.begin(), in_slab.end(), true)));

  OsmesaRenderer renderer;
  Font font;
  const Image image = paint_frame(renderer, font, spec, f);
  const FrameLayout layout = layout_frame(700, 700, spec.view, false);
  const PlotMapping m{spec.view, layout.plot};
  int drawn = 0, absent = 0;
  for (size_t i = 0; i < f.size(); ++i) {
    const double px = m.px(f.x[i]), py = m.py(f.y[i]);
    // Skip particles next to a slab particle (its disc could cover them) or the plot's edge.
    bool crowded = false;
    for (size_t j = 0; j < f.size(); ++j)
      if (j != i && in_slab[j] && std::hypot(m.px(f.x[j]) - px, m.py(f.y[j]) - py) < 6) crowded = true;
    if (crowded || px < layout.plot.x + 25 || py < layout.plot.y + 45 || px > layout.plot.right() - 25 ||
        py > layout.plot.bottom() - 25)
      continue;
    const Rgb c = image.at(static_cast<int>(px), static_cast<int>(py));
    if (in_slab[i]) {
      CHECK(c == kBlack);
      ++drawn;
    } else {
      CHECK(c == kWhite);
      ++absent;
    }
  }
  CHECK(drawn > 30);
  CHECK(absent > 100);
}

TEST_CASE("the fitted camera looks at the centre of mass and frames the farthest particle", "[view3d]") {
  FrameData f;
  f.dimension = 3;
  f.x = {-1, 1, 0, 0}, f.y = {0, 0, 5, -5}, f.z = {0, 0, 0, 0};
  const Camera c = fitted_camera(f, 0.5);
  CHECK(c.target.x == Approx(0.0).margin(1e-12));
  CHECK(framed_radius(c) == Approx(5.5));
  // From any angle the farthest particle projects inside the viewport.
  for (double az : {0.0, 90.0, 200.0})
    for (double el : {-60.0, 0.0, 45.0}) {
      Camera turned = c;
      turned.azimuth_deg = az, turned.elevation_deg = el;
      for (size_t i = 0; i < f.size(); ++i) {
        const Projected p = project(turned, {0, 0, 100, 100}, {f.x[i], f.y[i], f.z[i]});
        CHECK(p.px > 0);
        CHECK(p.px < 100);
        CHECK(p.py > 0);
        CHECK(p.py < 100);
      }
    }
}
