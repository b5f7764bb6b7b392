// Typed view of a normalised run configuration (see schema.h for every key's meaning).
#pragma once

#include "core/config/schema.h"

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace sphdrop {

enum class EnergyForm { Symmetric, Asymmetric };
enum class Integrator { KickDriftKick, Midpoint };
enum class DeformationMethod { Instant, Incremental, Impulse };

/// Constants of the model: fluid, kernel and time stepping; what a Simulation needs.
struct PhysicsParams {
  int dimension = 2;
  double a = 2.0, b = 0.5, k_B = 1.0;
  int dof = 2;
  double shear_viscosity = 1.0, bulk_viscosity = 0.1, conductivity = 5.0;
  double h0 = 2.25;              // pilot smoothing length D * spacing
  double adke_k = 1.0, adke_eps = 0.0;
  bool adke_inverted = false;    // lambda = k (rho_hat/g)^(+eps) instead of ^(-eps)
  double cohesion_range = 2.0;   // H/h
  double neighbor_skin = 0.225;  // absolute length
  EnergyForm energy_form = EnergyForm::Symmetric;
  Integrator integrator = Integrator::KickDriftKick;
  double dt = 0.005;
};

struct FrameOptions {
  int width = 800, height = 800;
  std::string style = "paper";
  std::string color_by = "density";
  std::string colormap = "viridis";
  std::optional<std::array<double, 2>> limits;
  std::optional<std::array<double, 4>> view;
  double particle_radius = 0.0;  // 0 = 0.4 * spacing
};

struct OutputOptions {
  long energy_every = 100, snapshot_every = 5000, frame_every = 1000, checkpoint_every = 10000;
  bool keep_checkpoints = false;
  bool frames = true;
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
