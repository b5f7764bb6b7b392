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

// The options below hold no defaults of their own: RunConfig::from_json fills every member from
// the schema table (defaults() is the configuration of all defaults).
struct FrameOptions {
  int width{}, height{};
  std::string style;
  std::string color_by;
  std::string colormap;
  std::optional<std::array<double, 2>> limits;
  std::optional<std::array<double, 4>> view;
  double particle_radius{};  // resolved: 0 in the document = 0.4 * spacing
  std::string view3d;
  double camera_azimuth{}, camera_elevation{}, camera_distance{};  // degrees; 0 = fit
  double slice_offset{}, slice_half_width{};  // 0 = spacing
  std::string smoothing_circles;  // off, sample, all
  bool velocity_arrows{}, inertia_ellipse{}, interface_layer{};
};

struct OutputOptions {
  long energy_every{}, snapshot_every{}, frame_every{}, checkpoint_every{};
  bool keep_checkpoints{};
  bool frames{};
  bool movie{};   // movie.mp4 from the frames (only with frames)
  int movie_fps{};
  FrameOptions frame;
};

enum class LatticeShape { Square, Round };

struct InitialOptions {
  std::vector<int> lattice;
  LatticeShape shape{};
  double spacing{}, mass{}, temperature{};
  std::optional<std::string> from_checkpoint;
  std::optional<std::string> from_job;
  double aspect_ratio{};
  DeformationMethod deformation{};
  int deformation_increments{};
  int deformation_relax_steps{};
};

struct RunConfig {
  PhysicsParams physics;
  InitialOptions initial;
  long steps{};
  OutputOptions output;
  config::json normalised;  // the document it came from, defaults filled in

  /// Builds from any configuration document; validates and throws config::ConfigError.
  static RunConfig from_json(const config::json& input);
  /// Builds from a document that config::check (or normalise) has already validated and
  /// normalised, without validating it again; keys it lacks take their defaults. Throws
  /// config::ConfigError if a value has the wrong type.
  static RunConfig from_normalised(const config::json& normalised);
  /// Every key at its default (the paper's formation run).
  static const RunConfig& defaults();
  long particle_count() const;

 private:
  static RunConfig read(const config::json& document);  // a complete, valid document
};

}  // namespace sphdrop
