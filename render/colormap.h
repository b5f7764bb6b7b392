// Perceptually uniform colour maps (viridis, magma, inferno, plasma) for the `field` frame
// style and the colour bar.
#pragma once

#include "render/image.h"

#include <string>
#include <vector>

namespace sphdrop::render {

class Colormap {
 public:
  /// Throws std::invalid_argument naming the map and the choices when `name` is unknown.
  static Colormap named(const std::string& name);
  static const std::vector<std::string>& names();

  /// Colour at t in [0, 1] (clamped; NaN gives the low end), interpolated in the 256-entry table.
  Rgb at(double t) const;
  /// Colour of `value` between `lo` and `hi` (lo < hi).
  Rgb at(double value, double lo, double hi) const { return at((value - lo) / (hi - lo)); }
  const std::string& name() const { return name_; }

 private:
  Colormap(std::string name, const float (*table)[3]) : name_(std::move(name)), table_(table) {}
  std::string name_;
  const float (*table_)[3];
};

}  // namespace sphdrop::render
