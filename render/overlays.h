// Marks drawn over the particles of a 2-D frame or a slice, each a frame option (off by
// default), to answer the paper's questions in the picture itself:
// - smoothing-length circles: radius h_a around a spread-out sample or every particle;
// - velocity arrows: v scaled so that the 95th-percentile speed spans 5 % of the plot, with a
//   key arrow of a round speed; arrows longer than 3 key lengths are drawn at 3 (and the key
//   says so), so that a few fast vapour particles do not cover the drop;
// - the inertia ellipse: the uniform elliptic disc with the particles' second moments about
//   the centre of mass, I = sum m (x - x_c)(x - x_c)^T / sum m, semi-axes a = 2 sqrt(lambda_1),
//   b = 2 sqrt(lambda_2) (for a uniform disc of semi-axes a, b: <x'^2> = a^2/4), with a, b and
//   a/b printed;
// - the interface: the density-deficit layer rho_a < 0.95 rho_bulk, rho_bulk being the mean
//   density inside half the equivalent radius R = sqrt(2 <r^2>) (the core of `sphdrop analyze`).
#pragma once

#include "core/run/frame_data.h"
#include "render/canvas.h"
#include "render/frame_spec.h"
#include "render/view_box.h"

#include <vector>

namespace sphdrop::render {

inline constexpr double kInterfaceFraction = 0.95;
inline constexpr double kArrowCap = 3.0;
inline constexpr Rgb kInterfaceColour{230, 97, 0};
inline constexpr Rgb kSmoothingColour{31, 119, 180};
inline constexpr Rgb kArrowColour{214, 39, 40};
inline constexpr Rgb kEllipseColour{0, 158, 115};

struct InertiaEllipse {
  double cx = 0, cy = 0;
  double a = 0, b = 0;  // semi-axes, a >= b
  double angle = 0;     // of the a axis, radians from +x towards +y
};

/// The ellipse of the particles' (x, y) second moments, mass-weighted when the frame has
/// "mass". Throws std::invalid_argument for an empty frame.
InertiaEllipse inertia_ellipse(const FrameData& frame);

/// rho_bulk (see above). Throws std::invalid_argument naming the field when the frame has no
/// density of the right length.
double bulk_density(const FrameData& frame);

/// 1 for the particles of the interface layer, rho_a < fraction * rho_bulk.
std::vector<unsigned char> interface_mask(const FrameData& frame, double fraction = kInterfaceFraction);

/// About `count` particles spread over the drop: the nearest to each node of a square grid
/// over the particles' bounding box, without repeats.
std::vector<size_t> spread_sample(const FrameData& frame, int count = 25);

/// A round speed near the 95th percentile of |v| in the plane (0 when all are at rest or the
/// frame has no "velocity").
double key_speed(const FrameData& frame);

/// Notes in the corners of a plot, each on a white box, stacked away from its corner past the
/// notes already placed, so that notes never overlap.
class PlotNotes {
 public:
  enum Corner { TopLeft, TopRight, BottomLeft, BottomRight };
  PlotNotes(Canvas& canvas, const PixelRect& plot, int font_px);
  int font_px() const { return font_px_; }
  int pad() const { return pad_; }
  PlotNotes(const PlotNotes&) = delete;
  PlotNotes& operator=(const PlotNotes&) = delete;
  /// The box of `w` x `h` pixels nearest `corner` that overlaps no earlier note (filled white).
  PixelRect reserve(Corner corner, int w, int h);
  /// A line of text in its own box, drawn by flush(): after every overlay,
  /// so that no arrow, ring or ellipse is painted over a note.
  void text(Corner corner, const std::string& text, Rgb colour = kBlack);
  /// Draws the queued text notes.
  void flush();

 private:
  struct Pending {
    Corner corner;
    std::string text;
    Rgb colour;
  };
  Canvas& canvas_;
  PixelRect plot_;
  int font_px_, pad_;
  std::vector<PixelRect> taken_;
  std::vector<Pending> pending_;
};

/// Draws the requested overlays over a plot whose data-to-pixel mapping is `mapping`, with
/// their notes (key, a/b, legends) in the plot's corners. Throws std::invalid_argument naming
/// the option when the frame lacks what it needs (velocities, smoothing lengths, densities).
void draw_overlays(Canvas& canvas, const FrameSpec& spec, const FrameData& frame,
                   const PlotMapping& mapping, PlotNotes& notes);

}  // namespace sphdrop::render
