// The disc renderer: draws particles as filled, anti-aliased discs at their true positions.
// Everything else on a frame (axes, text, colour bar) is drawn on the CPU onto its result.
#pragma once

#include "render/image.h"
#include "render/view_box.h"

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

/// A renderer owns its drawing resources (an OSMesa context): use one per thread. Renderers in
/// different threads are independent and may draw at the same time.
class Renderer {
 public:
  virtual ~Renderer() = default;
  /// Draws the scene into a new image. Throws std::invalid_argument for a bad scene and
  /// std::runtime_error when the graphics library fails.
  virtual Image draw(const DiscScene& scene) = 0;
  /// Largest canvas side it can draw.
  virtual int max_size() const = 0;
  /// One line naming the implementation, e.g. "OSMesa llvmpipe (LLVM 15.0.6, 256 bits), 4x MSAA".
  virtual std::string description() const = 0;
};

/// Discs smaller than this radius in pixels are drawn at it, so that particles far smaller
/// than a pixel remain visible.
inline constexpr double kMinDiscRadiusPx = 0.5;

}  // namespace sphdrop::render
