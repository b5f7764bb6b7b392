// Selecting what a 3-D view shows: the slab of a slice, the camera placement of the lit views,
// and the centre of mass both are measured from.
#pragma once

#include "core/run/frame_data.h"
#include "render/camera.h"

#include <vector>

namespace sphdrop::render {

/// The mass-weighted centre of the particles (unit masses when the frame has no "mass" field);
/// z = 0 for a 2-D frame. Throws std::invalid_argument for a frame without particles.
Vec3 centre_of_mass(const FrameData& frame);

/// The particles `keep` selects (in order), with all their data: positions and every scalar
/// and vector field of the frame's length.
FrameData subset(const FrameData& frame, const std::vector<size_t>& keep);

/// Indices of the particles with |z - z0| < half_width. Throws std::invalid_argument naming
/// the problem for a frame without z positions.
std::vector<size_t> slab_indices(const FrameData& frame, double z0, double half_width);

/// A camera placement that keeps the whole drop in view: the target at the centre of mass and
/// the distance fitted to the farthest particle (plus the sphere radius). The angles are the
/// defaults; callers set their own.
Camera fitted_camera(const FrameData& frame, double sphere_radius);

/// Whether a frame carries 3-D positions.
inline bool is_3d(const FrameData& frame) {
  return frame.dimension == 3 && frame.z.size() == frame.x.size();
}

}  // namespace sphdrop::render
