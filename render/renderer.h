// The particle renderer: filled, anti-aliased discs at their true positions (2-D frames and
// slices) and lit, depth-tested spheres seen through a perspective camera (3-D views).
// Everything else on a frame (axes, text, colour bar, overlays) is drawn onto its result.
#pragma once

#include "render/camera.h"
#include "render/image.h"
#include "render/view_box.h"

#include <optional>
#include <string>
#include <vector>

namespace sphdrop::render {

/// What to draw: a canvas of `width` x `height` pixels cleared to `background`; the view box
/// is mapped onto `plot` (top-left origin), and discs are clipped to `plot`.
struct DiscScene {
  int width = 0, height = 0;
  PlotMapping mapping;
  Rgb background = kWhite;
  double radius = 1.0;              // disc radius in data units (the x scale is used)
  std::vector<double> x, y;         // centres in data units; non-finite ones are skipped
  std::vector<Rgb> colours;         // one per disc, or a single colour for all
};

/// Throws std::invalid_argument naming the problem (size, mismatched arrays, empty colours,
/// non-positive radius, plot rectangle outside the canvas).
void validate(const DiscScene& scene, int max_size);

/// Spheres of one radius lit by a head light (a light at the eye): ambient plus Lambert
/// diffuse plus a small specular highlight, each pixel showing the nearest sphere surface.
/// The camera's view fills `viewport` (top-left origin), and spheres are clipped to it.
/// Shading darkens with depth (from 100 % in front of the ball the camera frames to 60 % at its
/// back) so that what is behind reads as behind. A cut removes everything on the side of a plane that
/// its normal points to; spheres the plane crosses show their flat cut face, shaded darker.
struct SphereScene {
  int width = 0, height = 0;
  PixelRect viewport;
  Rgb background = kWhite;
  Camera camera;
  double radius = 1.0;             // data units
  std::vector<double> x, y, z;     // centres; non-finite ones are skipped
  std::vector<Rgb> colours;        // one per sphere, or a single colour for all
  struct Cut {
    Vec3 point, normal;      // normal: towards the half that is removed
    double face_shade = 1.0;  // the cut faces' colour relative to the spheres'
  };
  std::optional<Cut> cut;
};

/// Throws std::invalid_argument naming the problem, as for discs (and a bad camera).
void validate(const SphereScene& scene, int max_size);

/// A renderer owns its drawing resources (an OSMesa context): use one per thread. Renderers in
/// different threads are independent and may draw at the same time.
class Renderer {
 public:
  virtual ~Renderer() = default;
  /// Draws the scene into a new image. Throws std::invalid_argument for a bad scene and
  /// std::runtime_error when the graphics library fails.
  virtual Image draw(const DiscScene& scene) = 0;
  virtual Image draw(const SphereScene& scene) = 0;
  /// Largest canvas side it can draw.
  virtual int max_size() const = 0;
  /// One line naming the implementation, e.g. "OSMesa llvmpipe (LLVM 15.0.6, 256 bits), 4x MSAA".
  virtual std::string description() const = 0;
};

/// Discs smaller than this radius in pixels are drawn at it, so that particles far smaller
/// than a pixel remain visible.
inline constexpr double kMinDiscRadiusPx = 0.5;

}  // namespace sphdrop::render
