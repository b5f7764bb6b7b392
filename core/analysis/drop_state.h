// The measurements of one state of a drop that the validation studies average over time:
// Laplace pressure and surface tension, core density and temperature, shape by inertia and by
// extents, rings and density-deficit layers (2-D). A state comes from a snapshot (.vtp) or a
// checkpoint and is re-evaluated by the engine with the run's own physics, so the pressure is
// the engine's own pair virial.
//
//   core: r < R/2 about the centre of mass, R = R_eq (diagnostics.h: sqrt(2 <r^2>) in 2-D,
//         sqrt(5/3 <r^2>) in 3-D), volume V = (pi/4) R^2 or (pi/6) R^3; centre and R_eq are
//         those of the drop without the vapour that has left it (drop_moments: every
//         particle while none has left), so that a hot drop's evaporation does not move them;
//   P_core = (sum_core m |v|^2 + virial / 2) / (d V), virial = Simulation::pair_virial(core);
//   sigma = R P_core / (d - 1) (Young-Laplace in d dimensions, outside pressure 0: vacuum).
// R_eq assumes a uniform disc or ball; where the interface is diffuse against R (hot 3-D drops)
// the equimolar radius is also given: the radius of a uniform drop of density rho_core holding
// the mass M of the drop, R_e = (M / (c_d rho_core))^(1/d), c_2 = pi, c_3 = 4 pi / 3, and
// sigma_equimolar = R_e P_core / (d - 1), with M the mass of the drop without its vapour.
#pragma once

#include "core/analysis/analysis.h"
#include "core/io/vtp.h"
#include "core/particles.h"
#include "core/analysis/statistics.h"
#include "core/simulation.h"

#include <filesystem>
#include <vector>

namespace sphdrop::analysis {

struct DropState {
  long step = 0;
  double time = 0;
  std::size_t particles = 0;
  double radius = 0;                 // R_eq
  double radius_equimolar = 0;       // R_e
  double rho_core = 0, T_core = 0;   // means over the core
  double pressure_virial = 0, pressure_eos = 0;  // P_core; mean of p + p_co over the core
  double sigma_virial = 0, sigma_eos = 0;        // R P / (d - 1)
  double sigma_virial_equimolar = 0;             // R_e P_core / (d - 1)
  double aspect_inertia = 1;         // sqrt(lambda_max / lambda_min) of the inertia tensor
  double deformation = 0;            // (I_yy - I_xx) / (I_yy + I_xx)
  double deformation_liquid = 0;     // the same of the liquid (diagnostics.h)
  ExtentShape extents;               // 2-D; in 3-D of the liquid (rho >= rho_core/4) in x-y
  RingStructure rings;               // 2-D only
  SurfaceLayers layers;              // 2-D only
  double h_core = 0, h_outer = 0;    // mean smoothing length: core, and the outer spacing
};

/// Measures the current state of a simulation (it must have been evaluated: refresh()).
/// `spacing` is the run's lattice spacing (ring detection), `bin` the radial bin width.
template <int D>
DropState measure_drop(const Simulation<D>& sim, double spacing, double bin);

/// The integrated state (x, v, U, m, id) of a snapshot written by the run driver.
template <int D>
Particles<D> particles_from_snapshot(const io::Snapshot& snapshot);

/// A snapshot re-evaluated with `params` and measured.
template <int D>
DropState measure_snapshot(const io::Snapshot& snapshot, const PhysicsParams& params,
                           double spacing, double bin);

/// Every snapshot of a run directory (particles.pvd) with from <= t <= to, measured; the
/// dimension is params.dimension. An empty window (to < from) means all snapshots.
std::vector<DropState> measure_snapshots(const std::filesystem::path& run_dir,
                                         const PhysicsParams& params, double spacing, double bin,
                                         double from, double to);

/// Time averages over a window of states, each with its blocking standard error.
struct DropAverages {
  double from = 0, to = 0;
  std::size_t states = 0;
  BlockAverage sigma_virial, sigma_eos, pressure_virial, radius, rho_core, T_core;
  BlockAverage radius_equimolar, sigma_virial_equimolar;
  BlockAverage aspect_inertia, aspect_extent, rings, layers, equivalent_layers;
};
DropAverages average_states(const std::vector<DropState>& states);

}  // namespace sphdrop::analysis
