#include "render/renderer.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sphdrop::render {

void validate(const DiscScene& s, int max_size) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("disc scene: " + what); };
  if (s.width < 1 || s.height < 1 || s.width > max_size || s.height > max_size)
    fail("canvas " + std::to_string(s.width) + "x" + std::to_string(s.height) +
         " outside 1.." + std::to_string(max_size) + " pixels");
  if (s.x.size() != s.y.size())
    fail(std::to_string(s.x.size()) + " x positions but " + std::to_string(s.y.size()) + " y positions");
  if (s.colours.empty()) fail("no disc colour");
  if (s.colours.size() != 1 && s.colours.size() != s.x.size())
    fail(std::to_string(s.colours.size()) + " colours for " + std::to_string(s.x.size()) + " discs");
  if (!(s.radius > 0) || !std::isfinite(s.radius)) fail("disc radius must be positive");
  if (!s.mapping.view.valid()) fail("view box needs finite xmin < xmax and ymin < ymax");
  const PixelRect& p = s.mapping.rect;
  if (p.empty() || p.x < 0 || p.y < 0 || p.right() > s.width || p.bottom() > s.height)
    fail("plot rectangle outside the canvas");
}

void validate(const SphereScene& s, int max_size) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("sphere scene: " + what); };
  if (s.width < 1 || s.height < 1 || s.width > max_size || s.height > max_size)
    fail("canvas " + std::to_string(s.width) + "x" + std::to_string(s.height) +
         " outside 1.." + std::to_string(max_size) + " pixels");
  if (s.x.size() != s.y.size() || s.x.size() != s.z.size())
    fail(std::to_string(s.x.size()) + " x, " + std::to_string(s.y.size()) + " y and " +
         std::to_string(s.z.size()) + " z positions");
  if (s.colours.empty()) fail("no sphere colour");
  if (s.colours.size() != 1 && s.colours.size() != s.x.size())
    fail(std::to_string(s.colours.size()) + " colours for " + std::to_string(s.x.size()) + " spheres");
  if (!(s.radius > 0) || !std::isfinite(s.radius)) fail("sphere radius must be positive");
  if (!s.camera.valid()) fail("camera needs finite angles and target, distance > 0, fov in (1, 170)");
  if (s.cut && !(norm(s.cut->normal) > 0 && std::isfinite(norm(s.cut->normal)) &&
                 std::isfinite(norm(s.cut->point))))
    fail("cut plane needs a finite point and a non-zero normal");
  const PixelRect& p = s.viewport;
  if (p.empty() || p.x < 0 || p.y < 0 || p.right() > s.width || p.bottom() > s.height)
    fail("viewport outside the canvas");
}

}  // namespace sphdrop::render
