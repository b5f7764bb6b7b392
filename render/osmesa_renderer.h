// The Renderer on Mesa's off-screen OSMesa (llvmpipe, no display, no GPU): a core-profile
// GL 3.3+ context per renderer.
// - Discs: a single-sample framebuffer, each disc's edge coverage computed exactly in the
//   fragment shader and blended in particle order; point sprites (cheap) or, where a sprite
//   would exceed the driver's point-size cap (255 px on llvmpipe) or its centre lies off the
//   canvas, instanced quads.
// - Spheres: ray-cast impostors on instanced quads (per-pixel ray-sphere intersection, the
//   surface's own depth written to a depth buffer, a head light), into a multisampled
//   framebuffer where the driver offers one (GL_MAX_SAMPLES > 1; the edge coverage goes to the
//   samples by alpha-to-coverage) and with hard edges otherwise. Spheres that nearer ones hide
//   completely are left out on the CPU first (front to back against a per-pixel depth of what
//   is already covered), so a dense drop costs about its surface, not its volume.
// Shader programs are compiled the first time they are needed.
#pragma once

#include "render/renderer.h"

#include <memory>
#include <string>

namespace sphdrop::render {

struct OsmesaOptions {
  int max_samples = 4;  // upper bound on MSAA samples for spheres; 1 selects hard edges
  enum class Primitive { Automatic, Quads } primitive = Primitive::Automatic;
  /// Leave out spheres that nearer ones hide completely (a conservative test on the CPU, the
  /// picture unchanged): most of a dense 3-D drop is interior.
  bool occlusion_culling = true;
};

class OsmesaRenderer final : public Renderer {
 public:
  /// Creates the context (throws std::runtime_error if OSMesa cannot give GL 3.3 core).
  explicit OsmesaRenderer(OsmesaOptions options = {});
  ~OsmesaRenderer() override;
  OsmesaRenderer(const OsmesaRenderer&) = delete;
  OsmesaRenderer& operator=(const OsmesaRenderer&) = delete;

  Image draw(const DiscScene& scene) override;
  Image draw(const SphereScene& scene) override;
  int max_size() const override;
  std::string description() const override;

  /// Samples per pixel of sphere drawing (1 when multisampling is unavailable or disabled).
  int samples() const;
  /// The driver's largest point sprite, in pixels.
  float max_point_size() const;
  /// Spheres of the last sphere frame that occlusion culling left out.
  size_t hidden_spheres() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sphdrop::render
