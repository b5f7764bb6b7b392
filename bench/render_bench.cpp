// Render benchmark. Targets: a 900-particle 800x800 frame written in at most 50 ms, a
// 10^6-particle 2-D frame in at most 2 s (issue 4), a 10^6-particle 3-D lit frame in at most
// 3 s (issue 14), on Mesa's llvmpipe through OSMesa. Reports the median of several repetitions
// for each phase: particle drawing (GL + read-back), the whole painted frame (particles, axes,
// text, colour bar), PNG encoding, and the file written by FrameWriter.
//
// usage: render_bench [--quick] [--3d]  all cases, or only the 3-D one (--quick: fewer repetitions)
//        render_bench --frames N    only write N paper-style frames of the paper's 900-particle
//                                   drop through FrameWriter (for instruction counts:
//                                   scripts/frame-cost.sh runs it under callgrind with two N)
#include "render/font.h"
#include "render/frame_painter.h"
#include "render/frame_writer.h"
#include "render/osmesa_renderer.h"
#include "render/png_io.h"
#include "render/view3d.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace sphdrop;
using namespace sphdrop::render;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Median wall time of `repeats` calls, in milliseconds.
double median_ms(int repeats, const std::function<void()>& body) {
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    body();
    times.push_back(seconds_since(t0) * 1e3);
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

/// A side x side lattice drop (spacing 0.75) with small jitter and a density field.
FrameData lattice_drop(int side, unsigned seed) {
  FrameData f;
  f.time = 62.0;
  f.step = 12400;
  std::mt19937 random(seed);
  std::normal_distribution<double> jitter(0.0, 0.05);
  const double spacing = 0.75, centre = 0.5 * (side - 1) * spacing;
  f.x.reserve(static_cast<size_t>(side) * side);
  f.y.reserve(static_cast<size_t>(side) * side);
  auto& density = f.fields["density"];
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const double x = i * spacing - centre + jitter(random), y = j * spacing - centre + jitter(random);
      f.x.push_back(x);
      f.y.push_back(y);
      density.push_back(1.0 - 0.2 * (x * x + y * y) / (2 * centre * centre));
    }
  return f;
}

/// A ball cut from a side^3 lattice (spacing 0.85) with jitter: side 124 gives 10^6 particles.
FrameData lattice_ball(int side, unsigned seed) {
  FrameData f;
  f.dimension = 3;
  f.time = 100.0;
  std::mt19937 random(seed);
  std::normal_distribution<double> jitter(0.0, 0.05);
  const double spacing = 0.85, centre = 0.5 * (side - 1) * spacing, radius = 0.5 * side * spacing;
  auto& density = f.fields["density"];
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j)
      for (int k = 0; k < side; ++k) {
        const double x = i * spacing - centre, y = j * spacing - centre, z = k * spacing - centre;
        const double r2 = x * x + y * y + z * z;
        if (r2 > radius * radius) continue;
        f.x.push_back(x + jitter(random));
        f.y.push_back(y + jitter(random));
        f.z.push_back(z + jitter(random));
        density.push_back(1.8 - 0.6 * r2 / (radius * radius));
      }
  return f;
}

FrameSpec spec_for(const FrameData& f, bool field) {
  FrameSpec s;
  s.width = s.height = 800;
  s.field = field;
  s.radius = 0.3;
  s.view = view_around(f, s.radius);
  s.limits = {0.8, 1.0};
  return s;
}

void report(const char* what, double ms, double target_ms) {
  if (target_ms > 0)
    std::printf("  %-48s %9.2f ms   (target <= %.0f ms: %s)\n", what, ms, target_ms,
                ms <= target_ms ? "met" : "MISSED");
  else
    std::printf("  %-48s %9.2f ms\n", what, ms);
}

std::filesystem::path scratch(const char* name) {
  return std::filesystem::temp_directory_path() / (std::string("sphdrop-render-bench-") + name);
}

void bench_case(const char* title, int side, int repeats, double target_ms, OsmesaRenderer& renderer,
                Font& font) {
  const FrameData frame = lattice_drop(side, 1);
  std::printf("%s: %zu particles, 800x800\n", title, frame.size());
  for (bool field : {false, true}) {
    const FrameSpec spec = spec_for(frame, field);
    const FrameLayout layout = layout_frame(spec.width, spec.height, spec.view, spec.field);
    const DiscScene scene = disc_scene(spec, layout, frame);
    const char* style = field ? "field" : "paper";
    char label[96];
    std::snprintf(label, sizeof label, "%s: discs (OSMesa draw + read-back)", style);
    report(label, median_ms(repeats, [&] { renderer.draw(scene); }), 0);
    Image image;
    std::snprintf(label, sizeof label, "%s: painted frame (discs, axes, text)", style);
    report(label, median_ms(repeats, [&] { image = paint_frame(renderer, font, spec, frame); }), 0);
    std::snprintf(label, sizeof label, "%s: PNG encoding (zlib level 3)", style);
    report(label, median_ms(repeats, [&] { encode_png(image, {}); }), 0);
    const auto dir = scratch(style);
    FrameOptions options = RunConfig::defaults().output.frame;
    options.style = style;
    options.particle_radius = spec.radius;
    options.limits = spec.limits;
    FrameWriter writer(options, dir, FrameWriter::Reuse::Never);
    writer.write(frame, 0);  // fixes the view; the writer's own renderer warms up
    std::snprintf(label, sizeof label, "%s: frame written to PNG (FrameWriter)", style);
    report(label, median_ms(repeats, [&] { writer.write(frame, 1); }), target_ms);
    std::filesystem::remove_all(dir);
  }
}

void bench_3d(int side, int repeats, double target_ms, OsmesaRenderer& renderer, Font& font) {
  const FrameData frame = lattice_ball(side, 2);
  std::printf("3-D lit frame: %zu particles, 800x800\n", frame.size());
  for (View3d view : {View3d::Lit, View3d::HalfCut, View3d::Slice}) {
    FrameSpec spec = spec_for(frame, view == View3d::Lit);
    spec.view3d = view;
    spec.limits = {1.2, 1.8};
    const Camera fitted = fitted_camera(frame, spec.radius);
    spec.camera.target = fitted.target;
    spec.camera.distance = fitted.distance;
    char label[96];
    const char* name = to_string(view);
    if (view != View3d::Slice) {
      const FrameLayout layout = layout_frame(spec.width, spec.height, squared(spec.view), spec.field);
      const SphereScene scene = sphere_scene(spec, layout, frame);
      std::snprintf(label, sizeof label, "%s%s: spheres (OSMesa draw + read-back)", name,
                    spec.field ? " (field)" : "");
      report(label, median_ms(repeats, [&] { renderer.draw(scene); }), 0);
      std::printf("  %-48s %9zu of %zu\n", "  spheres hidden (occlusion culling)", renderer.hidden_spheres(),
                  frame.size());
    }
    Image image;
    std::snprintf(label, sizeof label, "%s%s: painted frame", name, spec.field ? " (field)" : "");
    report(label, median_ms(repeats, [&] { image = paint_frame(renderer, font, spec, frame); }), 0);
    std::snprintf(label, sizeof label, "%s: painted and written to PNG", name);
    const auto file = scratch("3d.png");
    report(label, median_ms(repeats, [&] {
             write_png(file, paint_frame(renderer, font, spec, frame), {});
           }),
           view == View3d::Lit ? target_ms : 0);
    std::filesystem::remove(file);
  }
}

/// N paper-style frames of the 900-particle drop through FrameWriter (the work frames add to
/// a run of the paper, without the simulation).
int write_frames(int count) {
  const auto dir = scratch("frames");
  FrameOptions options = RunConfig::defaults().output.frame;
  options.particle_radius = 0.3;
  FrameWriter writer(options, dir, FrameWriter::Reuse::Never);
  writer.set_caption("D = 3, k = 0.9, \u03B5 = 0.6");
  FrameData frame = lattice_drop(30, 1);
  for (int i = 0; i < count; ++i) {
    frame.step = 1000L * i;
    frame.time = 5.0 * i;
    writer.write(frame, i);
  }
  std::filesystem::remove_all(dir);
  std::printf("wrote %d frames\n", count);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 2 && !std::strcmp(argv[1], "--frames")) return write_frames(std::atoi(argv[2]));
  bool quick = false, only_3d = false;
  for (int i = 1; i < argc; ++i) {
    quick = quick || !std::strcmp(argv[i], "--quick");
    only_3d = only_3d || !std::strcmp(argv[i], "--3d");
  }
  auto t0 = std::chrono::steady_clock::now();
  OsmesaRenderer renderer;
  const double create_ms = seconds_since(t0) * 1e3;
  Font font;
  std::printf("render_bench: %s\n", renderer.description().c_str());
  report("context creation", create_ms, 0);
  t0 = std::chrono::steady_clock::now();
  renderer.draw(disc_scene(spec_for(lattice_drop(4, 1), false),
                           layout_frame(800, 800, {-5, 5, -5, 5}, false), lattice_drop(4, 1)));
  report("first disc draw (shader compilation)", seconds_since(t0) * 1e3, 0);
  t0 = std::chrono::steady_clock::now();
  {
    const FrameData ball = lattice_ball(4, 1);
    FrameSpec spec = spec_for(ball, false);
    spec.view3d = View3d::Lit;
    spec.camera = fitted_camera(ball, spec.radius);
    renderer.draw(sphere_scene(spec, layout_frame(800, 800, spec.view, false), ball));
  }
  report("first sphere draw (shader compilation)", seconds_since(t0) * 1e3, 0);
  if (!only_3d) {
    bench_case("small frame", 30, quick ? 5 : 30, 50.0, renderer, font);
    bench_case("large frame", 1000, quick ? 1 : 3, 2000.0, renderer, font);
  }
  bench_3d(124, quick ? 1 : 3, 3000.0, renderer, font);
  return 0;
}
