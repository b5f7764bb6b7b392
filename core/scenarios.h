// Initial conditions of the paper's two tests (sec. 3): a square (cubic) lattice at rest, and
// the area-preserving elliptic deformation of eq. 16, x' = x/(1+e), y' = (1+e) y, (1+e)^2 = a/b.
#pragma once

#include "core/config/run_config.h"
#include "core/particles.h"

namespace sphdrop {

/// The sites of the n_1 x ... x n_D lattice (x_i = (i - (n-1)/2) spacing, centred on the
/// origin) that `initial.shape` keeps, with equal masses, at rest, ordered with the first
/// index fastest. `Round` keeps the sites with sum_d ((2 i_d - (n_d - 1)) / n_d)^2 <= 1,
/// those inside the ellipse (ellipsoid) inscribed in the lattice's box.
template <int D>
Particles<D> make_lattice(const InitialOptions& initial);

/// The number of particles make_lattice gives (without making them).
long lattice_site_count(const InitialOptions& initial);

/// Moves to centre-of-mass coordinates, sets v = 0.
template <int D>
void move_to_rest_frame(Particles<D>& p);

/// Applies eq. 16 with elongation factor s = 1 + e (x /= s, y *= s) about the origin.
template <int D>
void stretch(Particles<D>& p, double s);

/// 1 + e for a target aspect ratio a/b: sqrt(a/b).
inline double elongation_factor(double aspect_ratio) { return std::sqrt(aspect_ratio); }

}  // namespace sphdrop
