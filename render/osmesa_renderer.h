// The Renderer on Mesa's off-screen OSMesa (llvmpipe, no display, no GPU): a core-profile
// GL 3.3+ context per renderer, a multisampled framebuffer object where the driver offers one
// (GL_MAX_SAMPLES > 1) and a single-sample one otherwise, and discs as point sprites (cheap)
// or, where a sprite would exceed the driver's point-size cap (255 px on llvmpipe) or its
// centre lies off the canvas, as instanced quads. Edges are anti-aliased by exact coverage:
// alpha-to-coverage with multisampling, blending without.
#pragma once

#include "render/renderer.h"

#include <memory>
#include <string>

namespace sphdrop::render {

struct OsmesaOptions {
  int max_samples = 4;  // upper bound on MSAA samples; 1 selects the single-sample path
  enum class Primitive { Automatic, Quads } primitive = Primitive::Automatic;
};

class OsmesaRenderer final : public Renderer {
 public:
  /// Creates the context (throws std::runtime_error if OSMesa cannot give GL 3.3 core).
  explicit OsmesaRenderer(OsmesaOptions options = {});
  ~OsmesaRenderer() override;
  OsmesaRenderer(const OsmesaRenderer&) = delete;
  OsmesaRenderer& operator=(const OsmesaRenderer&) = delete;

  Image draw(const DiscScene& scene) override;
  int max_size() const override;
  std::string description() const override;

  /// Samples per pixel actually used (1 when multisampling is unavailable or disabled).
  int samples() const;
  /// The driver's largest point sprite, in pixels.
  float max_point_size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sphdrop::render
