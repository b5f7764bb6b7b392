// Initial conditions of the paper's two tests (sec. 3): a square (cubic) lattice at rest, and
// the area-preserving elliptic deformation of eq. 16, x' = x/(1+e), y' = (1+e) y, (1+e)^2 = a/b.
#pragma once

#include "core/config/run_config.h"
#include "core/particles.h"

namespace sphdrop {

/// n_1 x ... x n_D lattice with the given spacing, centred on the origin
/// (x_i = (i - (n-1)/2) spacing), equal masses, at rest.
template <int D>
Particles<D> make_lattice(const InitialOptions& initial);

/// Moves to centre-of-mass coordinates, sets v = 0.
template <int D>
void move_to_rest_frame(Particles<D>& p);

/// Applies eq. 16 with elongation factor s = 1 + e (x /= s, y *= s) about the origin.
template <int D>
void stretch(Particles<D>& p, double s);

/// 1 + e for a target aspect ratio a/b: sqrt(a/b).
inline double elongation_factor(double aspect_ratio) { return std::sqrt(aspect_ratio); }

}  // namespace sphdrop
