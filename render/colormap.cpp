#include "render/colormap.h"

#include "render/colormap_data.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sphdrop::render {

const std::vector<std::string>& Colormap::names() {
  static const std::vector<std::string> list{"viridis", "magma", "inferno", "plasma"};
  return list;
}

Colormap Colormap::named(const std::string& name) {
  if (name == "viridis") return Colormap(name, detail::viridis_table);
  if (name == "magma") return Colormap(name, detail::magma_table);
  if (name == "inferno") return Colormap(name, detail::inferno_table);
  if (name == "plasma") return Colormap(name, detail::plasma_table);
  throw std::invalid_argument("unknown colour map '" + name +
                              "' (choose viridis, magma, inferno or plasma)");
}

Rgb Colormap::at(double t) const {
  if (!(t > 0.0)) t = 0.0;  // also NaN
  if (t > 1.0) t = 1.0;
  const double position = t * 255.0;
  const int i = std::min(static_cast<int>(position), 254);
  const double f = position - i;
  auto channel = [&](int c) {
    const double v = table_[i][c] + (table_[i + 1][c] - table_[i][c]) * f;
    return static_cast<std::uint8_t>(std::lround(v * 255.0));
  };
  return {channel(0), channel(1), channel(2)};
}

}  // namespace sphdrop::render
