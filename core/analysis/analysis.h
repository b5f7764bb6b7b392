// Measurements of finished runs, for validation against the paper (docs/validation.md):
// the radial structure of a drop, its interface, the deformation history of an oscillating
// drop and the dissipation of the formation run. Pure functions of data, tested on synthetic
// inputs with known answers.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <string>
#include <vector>

namespace sphdrop::analysis {

/// Number-density profile about the centre of mass: particles per unit area in rings of width
/// `bin`, and the ring radius at which it falls from 90 % to 10 % of its core value.
struct RadialProfile {
  std::vector<double> r;        // bin centres
  std::vector<double> density;  // mass per unit area in each ring
  double core_density = 0;      // mean over r < R/2
  double r90 = 0, r10 = 0;      // where the profile crosses 90 % and 10 % of core_density
  double width() const { return r10 - r90; }
};
RadialProfile radial_profile(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<double>& mass, double bin);

/// Concentric particle rings (the paper's "outermost concentric circles"): in the histogram of
/// particle radii (bins of `bin`), peaks are followed from the outermost one inwards while each
/// is a full ring (at least half of 2 pi r / spacing particles) cleanly separated from the
/// next one inside (the histogram between them dips below `contrast` times the peak).
struct RingStructure {
  int rings = 0;                // consecutive surface rings
  std::vector<double> radii;    // their radii, outermost last
  double outer_radius = 0;      // outermost ring
  double thickness = 0;         // outermost - innermost ring radius + spacing (0 if no ring)
};
RingStructure ring_structure(const std::vector<double>& x, const std::vector<double>& y,
                             double bin, double spacing, double contrast = 0.5);

/// The same count on given distances from a centre (a subset of a drop's particles).
RingStructure ring_structure_of_radii(const std::vector<double>& r, double bin, double spacing,
                                      double contrast = 0.5);

/// Surface layers by density deficit: the particles whose SPH density is below
/// `threshold` times the bulk density (the mean over r < R/2, R = sqrt(2 <r^2>) about the centre
/// of mass). Unlike the ring count of the whole drop, which follows the crystalline order of the
/// bulk, this counts only the layers that are thinner than the bulk. `layers` counts the full
/// rings among the deficit particles (ring_structure_of_radii, without the contrast test);
/// `equivalent_layers` is their number over the particles of one ring at their mean radius,
/// 2 pi r_mean / d, with d = 1/sqrt(n_core) the bulk spacing.
struct SurfaceLayers {
  int layers = 0;
  double equivalent_layers = 0;
  std::size_t deficit_particles = 0;
  double bulk_density = 0;
  double r_inner = 0, r_mean = 0, r_outer = 0;  // radii of the deficit particles
};
SurfaceLayers surface_layers(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<double>& rho, double bin, double threshold = 0.95);

/// Spatial texture of a particle field f (the temperature) over the particles selected by
/// `use`: d_a = f_a - mean, s_a = mean of d_b over the other particles within `radius` of a (its
/// neighbour shell). A smooth field has corr(d, s) near +1, noise near 0, a checkerboard (each
/// particle against its neighbours) near -1. `smoothed_sd` is the spread of (d_a + s_a) / 2,
/// which removes a checkerboard and keeps a smooth field: a checkerboard has a raw spread far
/// above it.
struct FieldTexture {
  std::size_t particles = 0;
  double mean = 0, sd = 0, min = 0, max = 0;
  double neighbour_correlation = 0;
  double smoothed_sd = 0;
};
FieldTexture field_texture(const std::vector<double>& x, const std::vector<double>& y,
                           const std::vector<double>& f, const std::vector<unsigned char>& use,
                           double radius);

/// Shape from the particle extents along the principal axes of the inertia tensor:
/// half the range of the projections on each axis, and their ratio (>= 1). The paper may have
/// measured its a/b so; the inertia ratio weighs the whole drop, the extents only its tips.
struct ExtentShape {
  double semi_major = 0, semi_minor = 0, aspect_ratio = 1;
  double angle = 0;  // of the major axis from x, radians
};
ExtentShape extent_shape(const std::vector<double>& x, const std::vector<double>& y);

/// Particle pairing (the tensile instability of SPH with a fixed kernel, Melean et al. 2004):
/// nearest-neighbour distances of the particles selected by `use`, and the fraction of them
/// whose nearest neighbour is closer than `threshold` times `spacing` (the mean spacing
/// 1/sqrt(number density) of the region).
struct Pairing {
  double median_nearest = 0;
  double paired_fraction = 0;
  std::size_t particles = 0;
};
Pairing pairing(const std::vector<double>& x, const std::vector<double>& y,
                const std::vector<unsigned char>& use, double spacing, double threshold = 0.5);

/// Tangential migration of boundary particles relative to the homogeneous (affine) flow. In
/// each state's own elliptic coordinates u = (x - x_c)/A, v = (y - y_c)/B (A, B from the second
/// moments of a uniform ellipse, axes along x and y), a particle carried by a homogeneous
/// deformation keeps its angle phi = atan2(v, u). Boundary particles are the outer
/// `boundary_fraction` of the first state by elliptic radius; `shift` is the change of their
/// mean |sin phi|: positive when they moved towards the ends of the first state's y-axis.
struct TangentialMigration {
  double shift = 0;
  double mean_abs_sin_before = 0, mean_abs_sin_after = 0;
  std::size_t particles = 0;
};
TangentialMigration tangential_migration(const std::vector<double>& x0,
                                         const std::vector<double>& y0,
                                         const std::vector<double>& x1,
                                         const std::vector<double>& y1,
                                         double boundary_fraction = 0.12);

/// Shape from the second moments about the centre of mass.
struct Shape {
  double cx = 0, cy = 0;
  double ixx = 0, iyy = 0, ixy = 0;
  double aspect_ratio = 1;  // sqrt(lambda_max / lambda_min)
  double deformation = 0;   // (I_yy - I_xx) / (I_yy + I_xx)
  double radius = 0;        // sqrt(2 <r^2>) (uniform disc)
};
Shape shape(const std::vector<double>& x, const std::vector<double>& y,
            const std::vector<double>& mass);

/// Zero crossings, extrema and period of a deformation history D(t).
struct Oscillation {
  std::vector<double> zero_crossings;                // linear interpolation
  std::vector<std::array<double, 2>> extrema;        // (t, D) at D's turning points, parabolic fit
  std::vector<double> period_estimates;              // between every other zero crossing
  double period = 0;                                 // mean of period_estimates (0 if none)
  double decay_rate = 0;                             // fit of log|D| at the extrema (0 if < 2)
};
Oscillation oscillation(const std::vector<double>& t, const std::vector<double>& D);

/// Kinetic-energy history: the peak and the time after it when KE falls to `fraction` of it.
struct Dissipation {
  double ke_max = 0, t_ke_max = 0;
  double t_dissipated = -1;  // -1 when never reached
};
Dissipation dissipation(const std::vector<double>& t, const std::vector<double>& ke,
                        double fraction = 0.05);

}  // namespace sphdrop::analysis
