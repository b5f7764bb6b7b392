// Typed view of a normalised run configuration (see schema.h for every key's meaning).
#pragma once

#include "core/config/schema.h"
#include "core/physics_params.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace sphdrop {

enum class DeformationMethod { Instant, Incremental, Impulse };

struct FrameOptions {
  int width = 800, height = 800;
  std::string style = "paper";
  std::string color_by = "density";
  std::string colormap = "viridis";
  std::optional<std::array<double, 2>> limits;
  std::optional<std::array<double, 4>> view;
  double particle_radius = 0.0;  // 0 = 0.4 * spacing
  std::string view3d = "auto";
  double camera_azimuth = 35.0, camera_elevation = 25.0, camera_distance = 0.0;  // degrees; 0 = fit
  double slice_offset = 0.0, slice_half_width = 0.0;  // 0 = spacing
  std::string smoothing_circles = "off";  // off, sample, all
  bool velocity_arrows = false, inertia_ellipse = false, interface_layer = false;
};

struct OutputOptions {
  long energy_every = 100, snapshot_every = 5000, frame_every = 1000, checkpoint_every = 10000;
  bool keep_checkpoints = false;
  bool frames = true;
  bool movie = true;   // movie.mp4 from the frames (only with frames)
  int movie_fps = 10;
  FrameOptions frame;
};

struct InitialOptions {
  std::vector<int> lattice{30, 30};
  double spacing = 0.75, mass = 1.0, temperature = 0.2;
  std::optional<std::string> from_checkpoint;
  std::optional<std::string> from_job;
  double aspect_ratio = 1.0;
  DeformationMethod deformation = DeformationMethod::Instant;
  int deformation_increments = 30;
  int deformation_relax_steps = 20;
};

struct RunConfig {
  PhysicsParams physics;
  InitialOptions initial;
  long steps = 130000;
  OutputOptions output;
  config::json normalised;  // the document it came from, defaults filled in

  /// Builds from any configuration document; validates and throws config::ConfigError.
  static RunConfig from_json(const config::json& input);
  long particle_count() const;
};

}  // namespace sphdrop
