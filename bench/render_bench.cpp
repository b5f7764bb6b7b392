// Render benchmark (issue 4 targets): a 900-particle 800x800 frame in at most 50 ms and a
// 10^6-particle frame in at most 2 s, on Mesa's llvmpipe through OSMesa. Reports the median
// of several repetitions for each phase: disc drawing (GL + read-back), the whole painted
// frame (discs, axes, text, colour bar), PNG encoding, and the file written by FrameWriter.
// usage: render_bench [--quick]   (--quick: fewer repetitions)
#include "render/font.h"
#include "render/frame_painter.h"
#include "render/frame_writer.h"
#include "render/osmesa_renderer.h"
#include "render/png_io.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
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
    std::printf("  %-44s %9.2f ms   (target <= %.0f ms: %s)\n", what, ms, target_ms,
                ms <= target_ms ? "met" : "MISSED");
  else
    std::printf("  %-44s %9.2f ms\n", what, ms);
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
    const auto dir = std::filesystem::temp_directory_path() / "sphdrop-render-bench";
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

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && !std::strcmp(argv[1], "--quick");
  auto t0 = std::chrono::steady_clock::now();
  OsmesaRenderer renderer;
  const double create_ms = seconds_since(t0) * 1e3;
  Font font;
  std::printf("render_bench: %s\n", renderer.description().c_str());
  report("context creation", create_ms, 0);
  t0 = std::chrono::steady_clock::now();
  renderer.draw(disc_scene(spec_for(lattice_drop(4, 1), false),
                           layout_frame(800, 800, {-5, 5, -5, 5}, false), lattice_drop(4, 1)));
  report("first draw (shader compilation)", seconds_since(t0) * 1e3, 0);
  bench_case("small frame", 30, quick ? 5 : 30, 50.0, renderer, font);
  bench_case("large frame", 1000, quick ? 1 : 3, 2000.0, renderer, font);
  return 0;
}
