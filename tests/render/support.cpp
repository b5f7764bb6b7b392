#include "support.h"

#include "core/io/vtp.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#ifndef SPHDROP_TEST_TMP
#define SPHDROP_TEST_TMP "/tmp/sphdrop-render-tests"
#endif

namespace sphdrop::test {

std::filesystem::path scratch_dir(const std::string& name) {
  const auto dir = std::filesystem::path(SPHDROP_TEST_TMP) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

FrameData synthetic_drop(int side, double stretch, double time, long step, double cx, double cy) {
  FrameData f;
  f.time = time;
  f.step = step;
  const double spacing = 0.75, radius = 0.5 * side * spacing;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      const double x = (i - 0.5 * (side - 1)) * spacing, y = (j - 0.5 * (side - 1)) * spacing;
      const double r2 = x * x + y * y;
      if (r2 > radius * radius) continue;
      f.x.push_back(cx + x * stretch);
      f.y.push_back(cy + y / stretch);
      f.fields["density"].push_back(0.9 + 0.3 * std::exp(-r2 / (0.3 * radius * radius)));
      f.fields["temperature"].push_back(0.2 + 0.05 * std::sqrt(r2) / radius);
      f.fields["smoothing_length"].push_back(2.25);
      f.fields["speed"].push_back(0.01 * std::sqrt(r2));
    }
  return f;
}

FrameData synthetic_ball(int side, double stretch, double time, long step) {
  FrameData f;
  f.time = time;
  f.step = step;
  f.dimension = 3;
  const double spacing = 0.85, radius = 0.5 * side * spacing;
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j)
      for (int k = 0; k < side; ++k) {
        const double x = (i - 0.5 * (side - 1)) * spacing, y = (j - 0.5 * (side - 1)) * spacing;
        const double z = (k - 0.5 * (side - 1)) * spacing;
        const double r = std::sqrt(x * x + y * y + z * z);
        if (r > radius) continue;
        f.x.push_back(x * stretch);
        f.y.push_back(y / std::sqrt(stretch));
        f.z.push_back(z / std::sqrt(stretch));
        f.vectors["velocity"].insert(f.vectors["velocity"].end(), {0.01 * z, 0.0, -0.01 * x});
        f.fields["density"].push_back(r < radius - spacing ? 1.8 : 1.3);
        f.fields["smoothing_length"].push_back(2.55);
        f.fields["mass"].push_back(1.0);
        f.fields["speed"].push_back(0.01 * std::hypot(x, z));
      }
  return f;
}

constexpr double kPi = 3.14159265358979323846;

static double stretch_at(double t) { return 1.0 + 0.3 * std::cos(2.0 * kPi * t / 40.0); }

void write_synthetic_run(const std::filesystem::path& dir, const config::json& config_patch,
                         int snapshots, double t_end) {
  std::filesystem::create_directories(dir / "particles");
  const config::json normalised = config::normalise(config_patch);
  std::ofstream(dir / "run.json") << config::json{{"program", "sphdrop"},
                                                   {"version", SPHDROP_VERSION},
                                                   {"config", normalised},
                                                   {"summary", config::json::object()}}
                                         .dump(2);
  std::vector<io::PvdEntry> entries;
  const bool ball = normalised.at("dimension").get<int>() == 3;
  for (int k = 0; k < snapshots; ++k) {
    const double t = snapshots > 1 ? t_end * k / (snapshots - 1) : 0.0;
    const long step = std::lround(t / 0.005);
    const FrameData f = ball ? synthetic_ball(8, stretch_at(t), t, step)
                             : synthetic_drop(12, stretch_at(t), t, step);
    io::Snapshot s;
    s.step = f.step;
    s.time = f.time;
    s.dimension = ball ? 3 : 2;
    for (size_t i = 0; i < f.size(); ++i)
      s.points.insert(s.points.end(), {f.x[i], f.y[i], ball ? f.z[i] : 0.0});
    for (const char* name : {"density", "smoothing_length"})
      s.arrays.push_back({name, 1, f.fields.at(name), false});
    if (!ball) s.arrays.push_back({"temperature", 1, f.fields.at("temperature"), false});
    std::vector<double> velocity = ball ? f.vectors.at("velocity") : std::vector<double>{};
    if (!ball)
      for (double v : f.fields.at("speed")) velocity.insert(velocity.end(), {v, 0.0, 0.0});
    s.arrays.push_back({"velocity", 3, velocity, false});
    char name[64];
    std::snprintf(name, sizeof name, "particles/particles_%05d.vtp", k);
    io::write_vtp(dir / name, s);
    entries.push_back({t, name});
  }
  io::write_pvd(dir / "particles.pvd", entries);
  std::ofstream csv(dir / "energy.csv");
  csv << "step,time,e_kinetic,e_thermal,e_cohesive,e_total,aspect_ratio,wall_s\n";
  for (int i = 0; i <= 200; ++i) {
    const double t = t_end * i / 200.0, s = stretch_at(t);
    const double ek = 1e-3 + std::pow(std::sin(2.0 * kPi * t / 40.0), 2) * std::exp(-t / 50.0);
    csv << i * 100 << "," << t << "," << ek << "," << 300 + t * 0.01 << "," << -900 - ek << ","
        << -600 + t * 0.01 << "," << s * s << ",0.1\n";
  }
}

InkStats ink(const render::Image& image, const render::PixelRect& rect, render::Rgb bg) {
  InkStats s;
  for (int y = rect.y; y < rect.bottom(); ++y)
    for (int x = rect.x; x < rect.right(); ++x) {
      const render::Rgb c = image.at(x, y);
      const double w = (std::abs(c.r - bg.r) + std::abs(c.g - bg.g) + std::abs(c.b - bg.b)) / (3.0 * 255.0);
      if (w <= 0) continue;
      s.weight += w;
      s.cx += w * (x + 0.5);
      s.cy += w * (y + 0.5);
      ++s.count;
    }
  if (s.weight > 0) s.cx /= s.weight, s.cy /= s.weight;
  return s;
}

Difference difference(const render::Image& a, const render::Image& b) {
  Difference d;
  if (a.width() != b.width() || a.height() != b.height()) {
    d.pixels = std::max(1L, static_cast<long>(a.width()) * a.height());
    d.max_channel = 255;
    return d;
  }
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      const int c = colour_distance(a.at(x, y), b.at(x, y));
      if (c) ++d.pixels, d.max_channel = std::max(d.max_channel, c);
    }
  return d;
}

int colour_distance(render::Rgb a, render::Rgb b) {
  return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

static bool closer_to_ink(render::Rgb c, render::Rgb ink_colour, render::Rgb bg) {
  auto d2 = [](render::Rgb a, render::Rgb b) {
    return (a.r - b.r) * (a.r - b.r) + (a.g - b.g) * (a.g - b.g) + (a.b - b.b) * (a.b - b.b);
  };
  return d2(c, ink_colour) < d2(c, bg);
}

int run_length_row(const render::Image& image, int y, render::Rgb ink_colour, render::Rgb bg) {
  int best = 0, run = 0;
  for (int x = 0; x < image.width(); ++x) {
    run = closer_to_ink(image.at(x, y), ink_colour, bg) ? run + 1 : 0;
    best = std::max(best, run);
  }
  return best;
}

int run_length_column(const render::Image& image, int x, render::Rgb ink_colour, render::Rgb bg) {
  int best = 0, run = 0;
  for (int y = 0; y < image.height(); ++y) {
    run = closer_to_ink(image.at(x, y), ink_colour, bg) ? run + 1 : 0;
    best = std::max(best, run);
  }
  return best;
}

}  // namespace sphdrop::test
