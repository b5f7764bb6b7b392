// The OSMesa disc renderer: position, radius, colour, clipping, the multisampled and the
// single-sample paths, point sprites against instanced quads, discs beyond the 255 px sprite
// cap, and two renderers drawing at once in different threads.
#include "render/osmesa_renderer.h"

#include "support.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <random>
#include <thread>

using namespace sphdrop::render;
using sphdrop::test::ink;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// 200 x 160 canvas; the view [0, 16] x [0, 14] maps onto the 160 x 140 rectangle at (20, 10):
/// 10 pixels per data unit, so data (x, y) lands at pixel (20 + 10 x, 10 + 10 (14 - y)).
DiscScene known_scene() {
  DiscScene s;
  s.width = 200;
  s.height = 160;
  s.mapping = {{0, 16, 0, 14}, {20, 10, 160, 140}};
  s.background = kWhite;
  s.radius = 2.0;
  s.x = {5.0};
  s.y = {10.0};
  s.colours = {{200, 30, 60}};
  return s;
}

DiscScene many_discs(int n, unsigned seed) {
  DiscScene s;
  s.width = 320;
  s.height = 240;
  s.mapping = {{-10, 10, -7.5, 7.5}, {0, 0, 320, 240}};
  s.radius = 0.25;
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> x(-11, 11), y(-8, 8);
  std::uniform_int_distribution<int> c(0, 255);
  for (int i = 0; i < n; ++i) {
    s.x.push_back(x(random));
    s.y.push_back(y(random));
    s.colours.push_back({static_cast<std::uint8_t>(c(random)), static_cast<std::uint8_t>(c(random)),
                         static_cast<std::uint8_t>(c(random))});
  }
  return s;
}

bool softpipe() {
  const char* driver = std::getenv("GALLIUM_DRIVER");
  return driver && std::string(driver) == "softpipe";
}

}  // namespace

TEST_CASE("a disc lands at its pixel with its radius and colour", "[disc]") {
  const int max_samples = GENERATE(4, 1);
  OsmesaRenderer renderer({max_samples, OsmesaOptions::Primitive::Automatic});
  INFO(renderer.description());
  if (max_samples == 1 || softpipe()) CHECK(renderer.samples() == 1);
  const DiscScene scene = known_scene();
  const Image image = renderer.draw(scene);
  REQUIRE(image.width() == 200);
  REQUIRE(image.height() == 160);
  const Rgb disc{200, 30, 60};
  // Centre (70, 50) in continuous pixel coordinates; radius 20 px.
  CHECK(image.at(70, 50) == disc);
  CHECK(image.at(70 + 17, 50) == disc);
  CHECK(image.at(70, 50 - 17) == disc);
  CHECK(image.at(70 + 22, 50) == kWhite);
  CHECK(image.at(70, 50 + 22) == kWhite);
  const auto stats = ink(image, {0, 0, 200, 160}, kWhite);
  CHECK(stats.cx == Approx(70.0).margin(0.15));
  CHECK(stats.cy == Approx(50.0).margin(0.15));  // not 110: rows are flipped
  // Coverage-weighted area, in units of the ink's own weight (the colour is not black).
  const double full = ink(image, {70, 50, 1, 1}, kWhite).weight;
  CHECK(stats.weight / full == Approx(kPi * 20 * 20).epsilon(0.01));
  CHECK(sphdrop::test::run_length_row(image, 50, disc, kWhite) == Approx(40).margin(1));
  CHECK(sphdrop::test::run_length_column(image, 70, disc, kWhite) == Approx(40).margin(1));
}

TEST_CASE("anti-aliased edges: partial coverage only in a one-pixel ring", "[disc]") {
  const int max_samples = GENERATE(4, 1);
  OsmesaRenderer renderer({max_samples, OsmesaOptions::Primitive::Automatic});
  DiscScene scene = known_scene();
  scene.colours = {kBlack};
  const Image image = renderer.draw(scene);
  int partial = 0;
  for (int y = 0; y < 160; ++y)
    for (int x = 0; x < 200; ++x) {
      const Rgb c = image.at(x, y);
      if (c == kBlack || c == kWhite) continue;
      ++partial;
      const double d = std::hypot(x + 0.5 - 70.0, y + 0.5 - 50.0);
      CHECK(std::fabs(d - 20.0) < 1.0);
    }
  CHECK(partial > 60);  // the circumference is about 126 px
}

TEST_CASE("discs are clipped to the plot rectangle", "[disc]") {
  OsmesaRenderer renderer;
  DiscScene scene = known_scene();
  scene.x = {0.0};  // centred on the left edge of the plot, pixel column 20
  scene.y = {7.0};  // row 80
  scene.colours = {kBlack};
  const Image image = renderer.draw(scene);
  CHECK(image.at(19, 80) == kWhite);
  CHECK(image.at(5, 80) == kWhite);
  CHECK(image.at(20, 80) == kBlack);
  CHECK(image.at(35, 80) == kBlack);
}

TEST_CASE("a disc centred off the canvas still shows its visible part", "[disc]") {
  OsmesaRenderer renderer;
  DiscScene scene;
  scene.width = scene.height = 100;
  scene.mapping = {{0, 100, 0, 100}, {0, 0, 100, 100}};
  scene.radius = 15;
  scene.x = {-5};
  scene.y = {50};
  scene.colours = {kBlack};
  const Image image = renderer.draw(scene);
  CHECK(image.at(0, 50) == kBlack);
  CHECK(image.at(8, 50) == kBlack);
  CHECK(image.at(11, 50) == kWhite);
}

TEST_CASE("discs wider than the 255 px sprite cap are drawn as quads at full size", "[disc]") {
  OsmesaRenderer renderer;
  REQUIRE(renderer.max_point_size() <= 1000.0f);
  DiscScene scene;
  scene.width = scene.height = 800;
  scene.mapping = {{0, 800, 0, 800}, {0, 0, 800, 800}};
  scene.radius = 300;  // 600 px across
  scene.x = {400};
  scene.y = {400};
  scene.colours = {kBlack};
  const Image image = renderer.draw(scene);
  CHECK(sphdrop::test::run_length_row(image, 400, kBlack, kWhite) == Approx(600).margin(1));
  CHECK(sphdrop::test::run_length_column(image, 400, kBlack, kWhite) == Approx(600).margin(1));
  CHECK(ink(image, {0, 0, 800, 800}, kWhite).weight == Approx(kPi * 300 * 300).epsilon(0.005));
}

TEST_CASE("point sprites and instanced quads give the same picture", "[disc]") {
  const DiscScene scene = many_discs(400, 7);
  OsmesaRenderer sprites({4, OsmesaOptions::Primitive::Automatic});
  OsmesaRenderer quads({4, OsmesaOptions::Primitive::Quads});
  const Image a = sprites.draw(scene), b = quads.draw(scene);
  const auto d = sphdrop::test::difference(a, b);
  CHECK(d.pixels == 0);
  CHECK(d.max_channel == 0);
  CHECK(ink(a, {0, 0, a.width(), a.height()}, kWhite).count > 2000);
}

TEST_CASE("sub-pixel discs stay visible", "[disc]") {
  OsmesaRenderer renderer;
  DiscScene scene = known_scene();
  scene.radius = 0.001;  // 0.01 px
  scene.colours = {kBlack};
  const Image image = renderer.draw(scene);
  const auto stats = ink(image, {0, 0, 200, 160}, kWhite);
  CHECK(stats.weight > 0.3);
  CHECK(stats.cx == Approx(70.0).margin(1.0));
  CHECK(stats.cy == Approx(50.0).margin(1.0));
}

TEST_CASE("two renderers in two threads give the bytes of one at a time", "[disc][threads]") {
  const DiscScene scene = many_discs(3000, 11);
  Image sequential;
  {
    OsmesaRenderer renderer;
    sequential = renderer.draw(scene);
  }
  Image results[2][3];
  auto work = [&](int k) {
    OsmesaRenderer renderer;
    for (auto& result : results[k]) result = renderer.draw(scene);
  };
  std::thread first(work, 0), second(work, 1);
  first.join();
  second.join();
  for (auto& per_thread : results)
    for (auto& result : per_thread) {
      CHECK(result.bytes().size() == sequential.bytes().size());
      CHECK(sphdrop::test::difference(result, sequential).pixels == 0);
      CHECK(result.bytes() == sequential.bytes());  // after the readable checks: byte identity
    }
}

TEST_CASE("bad scenes are rejected with the reason", "[disc]") {
  OsmesaRenderer renderer;
  DiscScene scene = known_scene();
  scene.y.push_back(1.0);
  CHECK_THROWS_WITH(renderer.draw(scene), Catch::Contains("1 x positions but 2 y positions"));
  scene = known_scene();
  scene.width = 0;
  CHECK_THROWS_WITH(renderer.draw(scene), Catch::Contains("canvas 0x160"));
  scene = known_scene();
  scene.colours = {kBlack, kBlack};
  CHECK_THROWS_WITH(renderer.draw(scene), Catch::Contains("2 colours for 1 discs"));
  scene = known_scene();
  scene.radius = 0;
  CHECK_THROWS_WITH(renderer.draw(scene), Catch::Contains("radius"));
  scene = known_scene();
  scene.mapping.rect = {100, 10, 160, 140};
  CHECK_THROWS_WITH(renderer.draw(scene), Catch::Contains("plot rectangle outside the canvas"));
  scene = known_scene();
  scene.x = {NAN};  // skipped, not an error
  CHECK(ink(renderer.draw(scene), {0, 0, 200, 160}, kWhite).count == 0);
}

// ---- spheres ----

namespace {

/// Two spheres on the z axis, `front_z` > `back_z` nearer a camera on the +z side; drawn in
/// the given order; 200 x 200, the view filling the canvas.
SphereScene two_spheres(double red_z, double blue_z, bool red_first, double azimuth) {
  SphereScene s;
  s.width = s.height = 200;
  s.viewport = {0, 0, 200, 200};
  s.camera.azimuth_deg = azimuth;
  s.camera.elevation_deg = 0;
  s.camera.distance = 20;
  s.radius = 1.0;
  const Rgb red{220, 20, 20}, blue{20, 20, 220};
  if (red_first) {
    s.x = {0, 0}, s.y = {0, 0}, s.z = {red_z, blue_z}, s.colours = {red, blue};
  } else {
    s.x = {0, 0}, s.y = {0, 0}, s.z = {blue_z, red_z}, s.colours = {blue, red};
  }
  return s;
}

bool reddish(Rgb c) { return c.r > 2 * c.b && c.r > 60; }
bool bluish(Rgb c) { return c.b > 2 * c.r && c.b > 60; }

}  // namespace

TEST_CASE("depth order: the nearer sphere shows, whatever the drawing order or camera side",
          "[sphere]") {
  const int max_samples = GENERATE(4, 1);
  OsmesaRenderer renderer({max_samples, OsmesaOptions::Primitive::Automatic});
  INFO(renderer.description());
  for (bool red_first : {true, false}) {
    INFO("red drawn first: " << red_first);
    // Camera on the +z side (azimuth 0): the sphere at z = +2 is in front.
    const Image from_front = renderer.draw(two_spheres(2.0, -2.0, red_first, 0.0));
    CHECK(reddish(from_front.at(100, 100)));
    // The same spheres from the -z side (azimuth 180): now the blue one is in front.
    const Image from_back = renderer.draw(two_spheres(2.0, -2.0, red_first, 180.0));
    CHECK(bluish(from_back.at(100, 100)));
    // Swapped depths, camera in front again: blue in front.
    const Image swapped = renderer.draw(two_spheres(-2.0, 2.0, red_first, 0.0));
    CHECK(bluish(swapped.at(100, 100)));
  }
}

TEST_CASE("a sphere lands where the camera projects it, with its projected radius", "[sphere]") {
  OsmesaRenderer renderer;
  SphereScene s;
  s.width = 300;
  s.height = 240;
  s.viewport = {50, 20, 200, 200};
  s.camera.azimuth_deg = 30;
  s.camera.elevation_deg = 20;
  s.camera.distance = 25;
  s.radius = 1.5;
  s.x = {2.0}, s.y = {-1.0}, s.z = {0.5};
  s.colours = {{200, 200, 200}};
  const Image image = renderer.draw(s);
  const Projected p = project(s.camera, s.viewport, {2.0, -1.0, 0.5});
  const double radius_px = s.radius / (p.depth * pixel_angle(s.camera, s.viewport.h));
  const auto stats = ink(image, {0, 0, 300, 240}, kWhite);
  CHECK(stats.cx == Approx(p.px).margin(0.6));
  CHECK(stats.cy == Approx(p.py).margin(0.6));
  // Lit: brightest near the middle (the head light faces it), darker towards the rim.
  const Rgb centre = image.at(static_cast<int>(p.px), static_cast<int>(p.py));
  const Rgb rim = image.at(static_cast<int>(p.px + 0.85 * radius_px), static_cast<int>(p.py));
  CHECK(centre.r > rim.r + 40);
  // The silhouette: about pi r^2 pixels that differ from the background.
  CHECK(stats.count == Approx(kPi * radius_px * radius_px).epsilon(0.08));
  // Nothing outside the viewport.
  CHECK(ink(image, {0, 0, 50, 240}, kWhite).count == 0);
}

TEST_CASE("a cut removes the spheres in front of its plane and shows the faces it cuts", "[sphere]") {
  OsmesaRenderer renderer;
  SphereScene s = two_spheres(0.0, -6.0, true, 0.0);  // red at the plane, blue well behind it
  s.x = {-2.0, 2.0};  // side by side on screen
  s.cut = SphereScene::Cut{{0, 0, 0}, {0, 0, 1}, 0.5};  // removes z > 0 (the camera's side)
  const Image cut = renderer.draw(s);
  const Projected red = project(s.camera, s.viewport, {-2.0, 0.0, 0.0});
  const Projected blue = project(s.camera, s.viewport, {2.0, 0.0, -6.0});
  // The red sphere is cut through its centre: its face shows, flat and at half the shade.
  const Rgb face = cut.at(static_cast<int>(red.px), static_cast<int>(red.py));
  CHECK(reddish(face));
  CHECK(face.r < 140);
  const Rgb face_off = cut.at(static_cast<int>(red.px + 3), static_cast<int>(red.py + 3));
  CHECK(std::abs(int(face.r) - int(face_off.r)) <= 2);  // flat: no shading across the face
  // The blue sphere behind the plane is untouched.
  CHECK(bluish(cut.at(static_cast<int>(blue.px), static_cast<int>(blue.py))));
  // A sphere wholly in front of the plane disappears.
  s.z = {3.0, -6.0};
  const Image gone = renderer.draw(s);
  const Projected front = project(s.camera, s.viewport, {-2.0, 0.0, 3.0});
  CHECK(gone.at(static_cast<int>(front.px), static_cast<int>(front.py)) == kWhite);
}

TEST_CASE("bad sphere scenes are rejected with the reason", "[sphere]") {
  OsmesaRenderer renderer;
  SphereScene s = two_spheres(1, -1, true, 0);
  s.z.pop_back();
  CHECK_THROWS_WITH(renderer.draw(s), Catch::Contains("2 x, 2 y and 1 z positions"));
  s = two_spheres(1, -1, true, 0);
  s.camera.distance = 0;
  CHECK_THROWS_WITH(renderer.draw(s), Catch::Contains("camera"));
  s = two_spheres(1, -1, true, 0);
  s.viewport = {150, 0, 100, 100};
  CHECK_THROWS_WITH(renderer.draw(s), Catch::Contains("viewport outside the canvas"));
  s = two_spheres(1, -1, true, 0);
  s.cut = SphereScene::Cut{{0, 0, 0}, {0, 0, 0}, 1.0};
  CHECK_THROWS_WITH(renderer.draw(s), Catch::Contains("cut plane"));
}

TEST_CASE("intersecting spheres meet along their true surfaces, not their centres' depths",
          "[sphere]") {
  // A (red, centre z = 0) and B (blue, centre z = -5, 12 to the right), radius 10, seen from
  // +z. Along y = 0 their surfaces z = sqrt(100 - x^2) and -5 + sqrt(100 - (x - 12)^2) cross
  // at x = 8.8: left of it A is in front, right of it B, although B's centre is farther.
  OsmesaRenderer renderer;
  SphereScene s;
  s.width = s.height = 400;
  s.viewport = {0, 0, 400, 400};
  s.camera.azimuth_deg = 0;
  s.camera.elevation_deg = 0;
  s.camera.distance = 150;
  s.camera.target = {6, 0, 0};
  s.radius = 10;
  s.x = {0, 12}, s.y = {0, 0}, s.z = {0, -5};
  s.colours = {{220, 20, 20}, {20, 20, 220}};
  const Image image = renderer.draw(s);
  auto at = [&](double x) {
    const double z = std::max(std::sqrt(std::max(0.0, 100 - x * x)), -5 + std::sqrt(std::max(0.0, 100 - (x - 12) * (x - 12))));
    const Projected p = project(s.camera, s.viewport, {x, 0, z});
    return image.at(static_cast<int>(p.px), static_cast<int>(p.py));
  };
  CHECK(reddish(at(7.0)));
  CHECK(reddish(at(8.0)));
  CHECK(bluish(at(9.6)));  // inside A's outline, behind B's surface
  CHECK(bluish(at(9.9)));
}

TEST_CASE("occlusion culling leaves the picture of a dense ball unchanged", "[sphere]") {
  // A ball of 20^3 lattice spheres that touch: most are hidden behind the surface.
  SphereScene s;
  s.width = s.height = 300;
  s.viewport = {0, 0, 300, 300};
  s.camera.distance = 60;
  s.radius = 0.5;
  std::mt19937 random(5);
  std::uniform_int_distribution<int> shade(60, 250);
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j)
      for (int k = 0; k < 20; ++k) {
        const double x = i - 9.5, y = j - 9.5, z = k - 9.5;
        if (x * x + y * y + z * z > 100) continue;
        s.x.push_back(x), s.y.push_back(y), s.z.push_back(z);
        s.colours.push_back({static_cast<std::uint8_t>(shade(random)), 100, 100});
      }
  const bool cut = GENERATE(false, true);
  if (cut) s.cut = SphereScene::Cut{{0.3, 0, 0}, {0.6, 0.2, 0.8}, 0.5};
  for (int samples : {4, 1}) {
    INFO("samples " << samples << ", cut " << cut);
    OsmesaRenderer culled({samples, OsmesaOptions::Primitive::Automatic, true});
    OsmesaRenderer full({samples, OsmesaOptions::Primitive::Automatic, false});
    const Image a = culled.draw(s), b = full.draw(s);
    CHECK(sphdrop::test::difference(a, b).pixels == 0);
    CHECK(culled.hidden_spheres() > s.x.size() / (cut ? 10 : 2));  // most of the interior
    CHECK(full.hidden_spheres() == 0);
    CHECK(ink(a, {0, 0, 300, 300}, kWhite).count > 10000);
  }
}

TEST_CASE("a sphere just behind a dense layer is not culled where it pokes through", "[sphere]") {
  // Blue spheres overlapping in a layer at z = 0 (their cores cover every pixel), and a red one
  // 0.03 r behind the layer's centres: its front pokes through between them.
  SphereScene s;
  s.width = s.height = 400;
  s.viewport = {0, 0, 400, 400};
  s.camera.azimuth_deg = 0, s.camera.elevation_deg = 0, s.camera.distance = 40;
  s.radius = 1.0;
  for (double x = -4; x <= 4.01; x += 0.6)
    for (double y = -4; y <= 4.01; y += 0.6) s.x.push_back(x), s.y.push_back(y), s.z.push_back(0), s.colours.push_back({20, 20, 220});
  s.x.push_back(0.5), s.y.push_back(0.5), s.z.push_back(-0.03), s.colours.push_back({220, 20, 20});  // between four
  OsmesaRenderer culled({4, OsmesaOptions::Primitive::Automatic, true});
  OsmesaRenderer full({4, OsmesaOptions::Primitive::Automatic, false});
  const Image a = culled.draw(s), b = full.draw(s);
  int red = 0;
  for (int y = 0; y < 400; ++y)
    for (int x = 0; x < 400; ++x) red += reddish(a.at(x, y));
  CHECK(red > 10);
  CHECK(sphdrop::test::difference(a, b).pixels == 0);
}
