// Helpers for the render tests: synthetic drops and run folders (no simulation needed), image
// measurements on decoded PNGs, and scratch folders.
#pragma once

#include "core/config/schema.h"
#include "core/run/frame_data.h"
#include "render/image.h"

#include <filesystem>
#include <string>

namespace sphdrop::test {

/// An empty scratch folder for one test: build/tests/render/tmp/<name>.
std::filesystem::path scratch_dir(const std::string& name);

/// A side x side lattice (spacing 0.75) cut to a disc, stretched by `stretch` along x and
/// squeezed by it along y, centred on (cx, cy); fields density (higher in the middle),
/// temperature, smoothing_length, speed.
FrameData synthetic_drop(int side, double stretch, double time, long step, double cx = 0.0,
                         double cy = 0.0);

/// A ball of particles on a cubic lattice (spacing 0.85) of `side`^3 cut to a sphere, stretched
/// by `stretch` along x, centred on (0, 0, 0): a 3-D frame with density (lower in the outer
/// shell), smoothing_length, mass, velocities (a slow rotation about y) and speed.
FrameData synthetic_ball(int side, double stretch, double time, long step);

/// A run folder as the run driver leaves it: run.json (the normalised configuration made from
/// `config_patch`), energy.csv, particles.pvd and particles/particles_NNNNN.vtp for
/// `snapshots` times evenly spaced in [0, t_end], the drop oscillating; a 3-D ball when the
/// patch says "dimension": 3.
void write_synthetic_run(const std::filesystem::path& dir, const config::json& config_patch,
                         int snapshots, double t_end);

/// Darkness-weighted statistics of the pixels inside `rect` that differ from `background`:
/// weight = mean channel distance from the background / 255.
struct InkStats {
  double weight = 0;      // sum of weights (area in pixels of full ink)
  double cx = 0, cy = 0;  // weighted centroid, continuous pixel coordinates
  int count = 0;          // pixels with any ink
};
InkStats ink(const render::Image& image, const render::PixelRect& rect, render::Rgb background);

/// Pixels in row `y` (or column `x`) of the longest run where the colour is closer to `ink`
/// than to `background`.
int run_length_row(const render::Image& image, int y, render::Rgb ink, render::Rgb background);
int run_length_column(const render::Image& image, int x, render::Rgb ink, render::Rgb background);

/// How two images of one size differ: pixels with any difference and the largest channel
/// difference (sizes must match; a size mismatch counts every pixel).
struct Difference {
  long pixels = 0;
  int max_channel = 0;
};
Difference difference(const render::Image& a, const render::Image& b);

/// Largest channel difference.
int colour_distance(render::Rgb a, render::Rgb b);

}  // namespace sphdrop::test
