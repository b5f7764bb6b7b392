#include "render/osmesa_renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/glext.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

namespace sphdrop::render {
namespace {

// Both primitives share one fragment shader: the coverage of a pixel by the disc is computed
// from its distance to the disc centre in window coordinates, with a one-pixel ramp.
constexpr const char* kFragmentShader = R"(#version 330 core
flat in vec2 v_center;
flat in vec4 v_colour;
uniform float u_radius;
out vec4 colour;
void main() {
  float coverage = clamp(u_radius + 0.5 - length(gl_FragCoord.xy - v_center), 0.0, 1.0);
  if (coverage <= 0.0) discard;
  colour = vec4(v_colour.rgb, coverage);
}
)";

// a_center is in window pixels (origin bottom-left), computed on the CPU in double precision.
constexpr const char* kPointVertexShader = R"(#version 330 core
layout(location = 0) in vec2 a_center;
layout(location = 1) in vec4 a_colour;
uniform vec2 u_canvas;
uniform float u_half;
flat out vec2 v_center;
flat out vec4 v_colour;
void main() {
  v_center = a_center;
  v_colour = a_colour;
  gl_Position = vec4(a_center / u_canvas * 2.0 - 1.0, 0.0, 1.0);
  gl_PointSize = 2.0 * u_half;
}
)";

constexpr const char* kQuadVertexShader = R"(#version 330 core
layout(location = 0) in vec2 a_center;
layout(location = 1) in vec4 a_colour;
uniform vec2 u_canvas;
uniform float u_half;
flat out vec2 v_center;
flat out vec4 v_colour;
const vec2 corners[4] = vec2[4](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0), vec2(1.0, 1.0));
void main() {
  v_center = a_center;
  v_colour = a_colour;
  vec2 window = a_center + corners[gl_VertexID] * u_half;
  gl_Position = vec4(window / u_canvas * 2.0 - 1.0, 0.0, 1.0);
}
)";

// Spheres: the quad of each sphere stands perpendicular to the ray from the eye through its
// centre and is wide enough for the silhouette cone (half-width r d / sqrt(d^2 - r^2)) plus
// the edge ramp. Each fragment intersects its ray with the sphere (view space, eye at the
// origin), shades the hit with a light at the eye and writes the hit's own depth.
constexpr const char* kSphereVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_center;
layout(location = 1) in vec4 a_colour;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform float u_radius;
uniform float u_pixel;
flat out vec3 v_center;
flat out vec4 v_colour;
flat out float v_radius;
out vec3 v_position;
const vec2 corners[4] = vec2[4](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0), vec2(1.0, 1.0));
void main() {
  vec3 c = (u_view * vec4(a_center, 1.0)).xyz;
  float d = length(c);
  float r = max(u_radius, 0.5 * u_pixel * d);  // at least half a pixel across
  float half_width = (d > 1.001 * r ? r * d / sqrt(d * d - r * r) : 4.0 * r) + u_pixel * d;  // + the edge ramp
  vec3 n = -c / d;
  vec3 helper = abs(n.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 ax = normalize(cross(helper, n));
  vec3 ay = cross(n, ax);
  vec3 p = c + (corners[gl_VertexID].x * ax + corners[gl_VertexID].y * ay) * half_width;
  v_center = c;
  v_colour = a_colour;
  v_radius = r;
  v_position = p;
  gl_Position = u_proj * vec4(p, 1.0);
}
)";

constexpr const char* kSphereFragmentShader = R"(#version 330 core
flat in vec3 v_center;
flat in vec4 v_colour;
flat in float v_radius;
in vec3 v_position;
uniform mat4 u_proj;
uniform float u_pixel;
uniform bool u_hard_edges;
uniform vec2 u_depth_range;  // nearest and farthest sphere centre, for the depth cue
uniform bool u_cut;
uniform vec3 u_cut_point;    // view space
uniform vec3 u_cut_normal;   // view space, towards the removed half
uniform float u_cut_face;    // shade of the cut faces
out vec4 colour;
const float ambient = 0.30, diffuse = 0.70, specular = 0.25, shininess = 40.0;
void main() {
  vec3 ray = normalize(v_position);
  float along = dot(ray, v_center);             // distance to the point of closest approach
  float miss2 = max(dot(v_center, v_center) - along * along, 0.0);
  float miss = sqrt(miss2);
  float coverage = clamp((v_radius - miss) / (u_pixel * along) + 0.5, 0.0, 1.0);
  if (coverage <= 0.0 || (u_hard_edges && coverage < 0.5)) discard;
  float chord = sqrt(max(v_radius * v_radius - miss2, 0.0));
  vec3 hit = ray * (along - chord);
  vec3 normal = normalize(hit - v_center);
  float lambert = max(dot(normal, -ray), 0.0);  // the light sits at the eye
  vec3 rgb = v_colour.rgb * (ambient + diffuse * lambert) + specular * pow(lambert, shininess);
  if (u_cut && dot(hit - u_cut_point, u_cut_normal) > 0.0) {
    // The near surface is cut away: the ray meets the flat cut face if it crosses the plane
    // inside the sphere, else nothing of this sphere.
    float t_plane = dot(u_cut_point, u_cut_normal) / dot(ray, u_cut_normal);
    if (!(t_plane > along - chord && t_plane < along + chord)) discard;
    hit = ray * t_plane;
    rgb = v_colour.rgb * u_cut_face * (ambient + diffuse * abs(dot(ray, u_cut_normal)));
  }
  float depth = -hit.z;
  float far_fraction = clamp((depth - u_depth_range.x) / max(u_depth_range.y - u_depth_range.x, 1e-6), 0.0, 1.0);
  rgb *= 1.0 - 0.4 * far_fraction;
  vec4 clip = u_proj * vec4(hit, 1.0);
  gl_FragDepth = clamp(0.5 * clip.z / clip.w + 0.5, 0.0, 1.0);
  colour = vec4(min(rgb, vec3(1.0)), u_hard_edges ? 1.0 : coverage);
}
)";

struct Instance {
  float x, y;
  std::uint8_t rgba[4];
};
static_assert(sizeof(Instance) == 12, "instance layout");

struct SphereInstance {
  float x, y, z;
  std::uint8_t rgba[4];
};
static_assert(sizeof(SphereInstance) == 16, "sphere instance layout");

void check_gl(const char* what) {
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "OpenGL error 0x%04x during %s", error, what);
    throw std::runtime_error(buffer);
  }
}

GLuint compile(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = "";
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw std::runtime_error(std::string("shader does not compile: ") + log);
  }
  return shader;
}

GLuint link(const char* vertex_source, const char* fragment_source) {
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex_source);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment_source);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[1024] = "";
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader does not link: ") + log);
  }
  return program;
}

/// Disc centres in window pixels in drawing order, cut into runs of one primitive each (so that
/// overlapping discs are painted in particle order whatever primitive draws them).
struct Batch {
  struct Run {
    bool quads;
    size_t first, count;
  };
  std::vector<Instance> instances;
  std::vector<Run> runs;
  void add(const Instance& instance, bool quads) {
    if (runs.empty() || runs.back().quads != quads) runs.push_back({quads, instances.size(), 0});
    instances.push_back(instance);
    ++runs.back().count;
  }
};

/// The spheres a frame draws, front to back, and the depth range they span (for tight clip
/// planes).
struct SphereBatch {
  std::vector<SphereInstance> instances;
  double nearest = std::numeric_limits<double>::infinity(), farthest = 0;
  size_t hidden = 0;  // left out by occlusion culling
};

/// Conservative occlusion culling on the CPU, in front-to-back order. Every pixel remembers
/// the farthest point (depth along the view direction) of the nearest sphere that fully covers
/// it; a sphere is hidden when every pixel its outline can touch is covered by a sphere whose
/// back (centre + r) is nearer than this sphere's front (centre - r), so nothing of it can show
/// whatever its own shading. Spheres a cut passes through do not cover (they may be hollow).
class OcclusionGrid {
 public:
  explicit OcclusionGrid(const PixelRect& viewport)
      : rect_(viewport), depth_(static_cast<size_t>(viewport.w) * viewport.h, INFINITY) {}

  /// `reach` bounds the outline (pixels), `core` is a radius inside it.
  bool hidden(double px, double py, double reach, double front) const {
    const int x0 = std::max(rect_.x, static_cast<int>(std::floor(px - reach)));
    const int x1 = std::min(rect_.right() - 1, static_cast<int>(std::ceil(px + reach)));
    const int y0 = std::max(rect_.y, static_cast<int>(std::floor(py - reach)));
    const int y1 = std::min(rect_.bottom() - 1, static_cast<int>(std::ceil(py + reach)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (!(depth_[index(x, y)] <= front)) return false;
    return true;
  }

  void cover(double px, double py, double core, double back) {
    if (core <= 0) return;
    const int x0 = std::max(rect_.x, static_cast<int>(std::ceil(px - core - 0.5)));
    const int x1 = std::min(rect_.right() - 1, static_cast<int>(std::floor(px + core - 0.5)));
    const int y0 = std::max(rect_.y, static_cast<int>(std::ceil(py - core - 0.5)));
    const int y1 = std::min(rect_.bottom() - 1, static_cast<int>(std::floor(py + core - 0.5)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double dx = x + 0.5 - px, dy = y + 0.5 - py;
        if (dx * dx + dy * dy > core * core) continue;
        float& d = depth_[index(x, y)];
        d = std::min(d, static_cast<float>(back));
      }
  }

 private:
  size_t index(int x, int y) const { return static_cast<size_t>(y - rect_.y) * rect_.w + (x - rect_.x); }
  PixelRect rect_;
  std::vector<float> depth_;
};

SphereBatch sphere_batch(const SphereScene& scene, bool cull) {
  struct Candidate {
    double depth, px, py, radius, radius_px;
    size_t index;
    bool cut_through;
  };
  const Camera& camera = scene.camera;
  const double pixel = pixel_angle(camera, scene.viewport.h);
  const Vec3 cut_normal = scene.cut ? normalised(scene.cut->normal) : Vec3{};
  std::vector<Candidate> candidates;
  candidates.reserve(scene.x.size());
  for (size_t i = 0; i < scene.x.size(); ++i) {
    const Vec3 p{scene.x[i], scene.y[i], scene.z[i]};
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const Projected q = project(camera, scene.viewport, p);
    // As the vertex shader: at least half a pixel across.
    const double r = std::max(scene.radius, 0.5 * pixel * q.depth);
    if (q.depth <= r) continue;  // at or behind the eye
    double cut_distance = 0;
    if (scene.cut) {
      cut_distance = dot(p - scene.cut->point, cut_normal);
      if (cut_distance > r) continue;  // wholly in the removed half
    }
    candidates.push_back({q.depth, q.px, q.py, r, r / (q.depth * pixel), i,
                          scene.cut && cut_distance > -r});
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.depth < b.depth; });
  SphereBatch batch;
  batch.instances.reserve(candidates.size());
  std::optional<OcclusionGrid> grid;
  if (cull) grid.emplace(scene.viewport);
  const bool one_colour = scene.colours.size() == 1;
  for (const Candidate& c : candidates) {
    if (grid) {
      // The outline of a sphere holds the disc of radius r / (depth pixel) about its projected
      // centre (the projection of its circle at the centre's depth); pixels whose centre is
      // 0.75 px inside it have full coverage (the shader's ramp reaches 0.5 px in). Off the axis
      // the outline is an ellipse up to 1 / cos^2(angle) wider, which 25 % plus the ramp bounds
      // for fields of view up to 50 degrees.
      if (grid->hidden(c.px, c.py, 1.25 * c.radius_px + 2.0, c.depth - c.radius)) {
        ++batch.hidden;
        continue;
      }
      if (!c.cut_through) grid->cover(c.px, c.py, c.radius_px - 0.75, c.depth + c.radius);
    }
    batch.nearest = std::min(batch.nearest, c.depth);
    batch.farthest = std::max(batch.farthest, c.depth);
    const Rgb colour = one_colour ? scene.colours[0] : scene.colours[c.index];
    batch.instances.push_back({static_cast<float>(scene.x[c.index]), static_cast<float>(scene.y[c.index]),
                               static_cast<float>(scene.z[c.index]), {colour.r, colour.g, colour.b, 255}});
  }
  return batch;
}

/// One framebuffer object with a colour and a depth renderbuffer.
struct Target {
  GLuint fbo = 0, colour = 0, depth = 0;
  int width = 0, height = 0, samples = 1;

  void release() {
    if (fbo) glDeleteFramebuffers(1, &fbo);
    for (GLuint* r : {&colour, &depth})
      if (*r) glDeleteRenderbuffers(1, r);
    fbo = colour = depth = 0;
    width = height = 0;
  }

  static GLuint storage(GLenum format, int sample_count, int w, int h) {
    GLuint renderbuffer = 0;
    glGenRenderbuffers(1, &renderbuffer);
    glBindRenderbuffer(GL_RENDERBUFFER, renderbuffer);
    if (sample_count > 1)
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, sample_count, format, w, h);
    else
      glRenderbufferStorage(GL_RENDERBUFFER, format, w, h);
    return renderbuffer;
  }

  /// (Re)creates it at this size; false when the driver cannot complete it.
  bool ensure(int w, int h, int sample_count) {
    if (fbo && w == width && h == height && sample_count == samples) return true;
    release();
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    colour = storage(GL_RGBA8, sample_count, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
    depth = storage(GL_DEPTH_COMPONENT24, sample_count, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    const bool ok = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glGetError();  // an incomplete multisample attempt may leave an error behind
    if (!ok) {
      release();
      return false;
    }
    width = w;
    height = h;
    samples = sample_count;
    return true;
  }
};

}  // namespace

struct OsmesaRenderer::Impl {
  OsmesaOptions options;
  OSMesaContext context = nullptr;
  std::array<std::uint8_t, 4 * 4 * 4> dummy{};  // the context's (unused) default framebuffer
  GLuint point_program = 0, quad_program = 0, sphere_program = 0;
  GLuint point_vao = 0, quad_vao = 0, sphere_vao = 0, vbo = 0;
  Target single, multi;
  int samples = 1, max_size = 0;
  float max_point = 1.0f;
  std::string renderer_name;
  std::vector<std::uint8_t> rgba;  // read-back buffer, kept between frames
  size_t hidden = 0;               // spheres culled in the last sphere frame

  void make_current() {
    if (!OSMesaMakeCurrent(context, dummy.data(), GL_UNSIGNED_BYTE, 4, 4))
      throw std::runtime_error("OSMesaMakeCurrent failed");
  }

  void create_context() {
    const int attributes[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0,
                              OSMESA_STENCIL_BITS, 0, OSMESA_ACCUM_BITS, 0,
                              OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                              OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    context = OSMesaCreateContextAttribs(attributes, nullptr);
    if (!context)
      throw std::runtime_error("OSMesa cannot create an OpenGL 3.3 core-profile context "
                               "(needs Mesa's gallium OSMesa, Debian libosmesa6)");
    make_current();
    const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    renderer_name = name ? name : "unknown";
  }

  void query_limits() {
    GLint max_samples = 1, max_rb = 0, dims[2] = {0, 0};
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, dims);
    GLfloat range[2] = {1.0f, 1.0f};
    glGetFloatv(GL_POINT_SIZE_RANGE, range);
    check_gl("limit queries");
    samples = std::max(1, std::min<int>(options.max_samples, max_samples));
    max_size = std::min<int>({max_rb, dims[0], dims[1]});
    max_point = range[1];
  }

  void create_buffers() {
    glGenBuffers(1, &vbo);
    glEnable(GL_PROGRAM_POINT_SIZE);
    check_gl("buffer set-up");
  }

  /// A vertex array of two attributes (position, colour), per instance or per vertex; the
  /// attribute pointers are set at each draw.
  static GLuint vertex_array(bool per_instance) {
    GLuint vao = 0;
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
    glVertexAttribDivisor(0, per_instance ? 1 : 0);
    glVertexAttribDivisor(1, per_instance ? 1 : 0);
    glBindVertexArray(0);
    return vao;
  }

  /// The disc programs, compiled at the first disc frame.
  void ensure_disc_pipeline() {
    if (quad_program) return;
    quad_program = link(kQuadVertexShader, kFragmentShader);
    point_program = link(kPointVertexShader, kFragmentShader);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    point_vao = vertex_array(false);
    quad_vao = vertex_array(true);
    check_gl("disc pipeline set-up");
  }

  /// The sphere program, compiled at the first sphere frame.
  void ensure_sphere_pipeline() {
    if (sphere_program) return;
    sphere_program = link(kSphereVertexShader, kSphereFragmentShader);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    sphere_vao = vertex_array(true);
    check_gl("sphere pipeline set-up");
  }

  void ensure_single(int width, int height) {
    if (!single.ensure(width, height, 1))
      throw std::runtime_error("OSMesa: cannot create a " + std::to_string(width) + "x" +
                               std::to_string(height) + " framebuffer");
  }

  /// The framebuffer spheres are drawn into: multisampled while the driver completes one.
  Target& sphere_target(int width, int height) {
    ensure_single(width, height);
    if (samples > 1 && multi.ensure(width, height, samples)) return multi;
    samples = 1;  // drivers that report GL_MAX_SAMPLES > 1 but cannot complete it
    return single;
  }

  Batch batch(const DiscScene& s, double half) const {
    Batch b;
    const PlotMapping& m = s.mapping;
    const PixelRect& p = m.rect;
    const double top = s.height;
    const bool points_allowed =
        options.primitive == OsmesaOptions::Primitive::Automatic && 2.0 * half <= max_point;
    const bool one_colour = s.colours.size() == 1;
    b.instances.reserve(s.x.size());
    for (size_t i = 0; i < s.x.size(); ++i) {
      const double wx = m.px(s.x[i]), wy = top - m.py(s.y[i]);  // window: y up
      if (!std::isfinite(wx) || !std::isfinite(wy)) continue;
      // Cull discs that cannot touch the plot rectangle.
      if (wx + half < p.x || wx - half > p.right() || wy + half < top - p.bottom() ||
          wy - half > top - p.y)
        continue;
      const Rgb c = one_colour ? s.colours[0] : s.colours[i];
      const Instance instance{static_cast<float>(wx), static_cast<float>(wy), {c.r, c.g, c.b, 255}};
      // A point is clipped away as a whole when its centre leaves the canvas.
      const bool centre_inside = wx >= 0 && wx <= s.width && wy >= 0 && wy <= s.height;
      b.add(instance, !(points_allowed && centre_inside));
    }
    return b;
  }

  void draw_batch(GLuint program, GLuint vao, size_t offset, size_t count, bool quads,
                  const DiscScene& s, float radius_px, float half) {
    if (count == 0) return;
    glUseProgram(program);
    glUniform2f(glGetUniformLocation(program, "u_canvas"), static_cast<float>(s.width),
                static_cast<float>(s.height));
    glUniform1f(glGetUniformLocation(program, "u_half"), half);
    glUniform1f(glGetUniformLocation(program, "u_radius"), radius_px);
    glBindVertexArray(vao);
    const auto base = static_cast<std::uintptr_t>(offset * sizeof(Instance));
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(Instance), reinterpret_cast<void*>(base));
    glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(Instance),
                          reinterpret_cast<void*>(base + offsetof(Instance, rgba)));
    if (quads)
      glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(count));
    else
      glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(count));
  }

  void begin(const Target& target, int width, int height, Rgb bg, const PixelRect& clip, bool depth) {
    glBindFramebuffer(GL_FRAMEBUFFER, target.fbo);
    glViewport(0, 0, width, height);
    glDisable(GL_SCISSOR_TEST);
    glClearColor(bg.r / 255.0f, bg.g / 255.0f, bg.b / 255.0f, 1.0f);
    glClearDepth(1.0);
    glClear(depth ? GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT : GL_COLOR_BUFFER_BIT);
    glEnable(GL_SCISSOR_TEST);
    glScissor(clip.x, height - clip.bottom(), clip.w, clip.h);
  }

  Image read_back(const Target& drawn, int width, int height) {
    if (drawn.fbo != single.fbo) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, drawn.fbo);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, single.fbo);
      glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, single.fbo);
    rgba.resize(static_cast<size_t>(width) * height * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    glFinish();
    check_gl("read-back");
    Image image(width, height, Image::Uninitialised{});
    auto& out = image.bytes();
    for (int row = 0; row < height; ++row) {  // GL rows run bottom-up
      const std::uint8_t* from = &rgba[static_cast<size_t>(height - 1 - row) * width * 4];
      std::uint8_t* to = &out[static_cast<size_t>(row) * width * 3];
      for (int x = 0; x < width; ++x) std::memcpy(to + 3 * x, from + 4 * x, 3);
    }
    return image;
  }
};

OsmesaRenderer::OsmesaRenderer(OsmesaOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->create_context();
  try {
    impl_->query_limits();
    impl_->create_buffers();
  } catch (...) {
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(impl_->context);
    throw;
  }
}

OsmesaRenderer::~OsmesaRenderer() {
  if (!impl_ || !impl_->context) return;
  if (OSMesaGetCurrentContext() == impl_->context) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(impl_->context);
}

Image OsmesaRenderer::draw(const DiscScene& scene) {
  validate(scene, impl_->max_size);
  Impl& g = *impl_;
  g.make_current();
  g.ensure_disc_pipeline();
  g.ensure_single(scene.width, scene.height);
  const double radius_px = std::max(scene.radius * scene.mapping.pixels_per_unit_x(), kMinDiscRadiusPx);
  const double half = radius_px + 1.0;  // sprite half-size: the disc plus its anti-aliasing ramp
  const Batch batch = g.batch(scene, half);

  g.begin(g.single, scene.width, scene.height, scene.background, scene.mapping.rect, false);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

  glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
  glBufferData(GL_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(std::max<size_t>(batch.instances.size(), 1) * sizeof(Instance)),
               batch.instances.data(), GL_STREAM_DRAW);
  const auto r = static_cast<float>(radius_px), h = static_cast<float>(half);
  for (const Batch::Run& run : batch.runs)
    g.draw_batch(run.quads ? g.quad_program : g.point_program, run.quads ? g.quad_vao : g.point_vao,
                 run.first, run.count, run.quads, scene, r, h);
  glDisable(GL_SCISSOR_TEST);
  check_gl("disc drawing");
  return g.read_back(g.single, scene.width, scene.height);
}

Image OsmesaRenderer::draw(const SphereScene& scene) {
  validate(scene, impl_->max_size);
  Impl& g = *impl_;
  g.make_current();
  g.ensure_sphere_pipeline();
  const Target& target = g.sphere_target(scene.width, scene.height);
  const PixelRect& vp = scene.viewport;

  const SphereBatch batch = sphere_batch(scene, g.options.occlusion_culling);
  g.hidden = batch.hidden;
  const std::vector<SphereInstance>& instances = batch.instances;
  const double nearest = batch.nearest, farthest = batch.farthest;
  const double near_clip = std::isfinite(nearest) ? std::max(nearest - 2 * scene.radius, 1e-3 * farthest) : 0.1;
  const double far_clip = std::isfinite(nearest) ? farthest + 2 * scene.radius : 1.0;

  g.begin(target, scene.width, scene.height, scene.background, vp, true);
  glViewport(vp.x, scene.height - vp.bottom(), vp.w, vp.h);
  glDisable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  const bool multisampled = target.samples > 1;
  if (multisampled) glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  else glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);

  const GLuint program = g.sphere_program;
  glUseProgram(program);
  const auto view = view_matrix(scene.camera);
  const auto proj = projection_matrix(scene.camera, static_cast<double>(vp.w) / vp.h, near_clip, far_clip);
  glUniformMatrix4fv(glGetUniformLocation(program, "u_view"), 1, GL_FALSE, view.data());
  glUniformMatrix4fv(glGetUniformLocation(program, "u_proj"), 1, GL_FALSE, proj.data());
  glUniform1f(glGetUniformLocation(program, "u_radius"), static_cast<float>(scene.radius));
  glUniform1f(glGetUniformLocation(program, "u_pixel"),
              static_cast<float>(pixel_angle(scene.camera, vp.h)));
  glUniform1i(glGetUniformLocation(program, "u_hard_edges"), multisampled ? 0 : 1);
  // The depth cue spans the ball the camera frames, the same for every frame of a run whatever
  // strays outside it.
  const double reach = framed_radius(scene.camera);
  glUniform2f(glGetUniformLocation(program, "u_depth_range"),
              static_cast<float>(scene.camera.distance - reach), static_cast<float>(scene.camera.distance + reach));
  glUniform1i(glGetUniformLocation(program, "u_cut"), scene.cut ? 1 : 0);
  if (scene.cut) {
    const Vec3 n = normalised(scene.cut->normal), q = scene.cut->point;
    // Into view space: the point through the full view matrix, the normal through its rotation.
    const float point[3] = {static_cast<float>(view[0] * q.x + view[4] * q.y + view[8] * q.z + view[12]),
                            static_cast<float>(view[1] * q.x + view[5] * q.y + view[9] * q.z + view[13]),
                            static_cast<float>(view[2] * q.x + view[6] * q.y + view[10] * q.z + view[14])};
    const float normal[3] = {static_cast<float>(view[0] * n.x + view[4] * n.y + view[8] * n.z),
                             static_cast<float>(view[1] * n.x + view[5] * n.y + view[9] * n.z),
                             static_cast<float>(view[2] * n.x + view[6] * n.y + view[10] * n.z)};
    glUniform3fv(glGetUniformLocation(program, "u_cut_point"), 1, point);
    glUniform3fv(glGetUniformLocation(program, "u_cut_normal"), 1, normal);
    glUniform1f(glGetUniformLocation(program, "u_cut_face"), static_cast<float>(scene.cut->face_shade));
  }

  glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
  glBufferData(GL_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(std::max<size_t>(instances.size(), 1) * sizeof(SphereInstance)),
               instances.data(), GL_STREAM_DRAW);
  glBindVertexArray(g.sphere_vao);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(SphereInstance), nullptr);
  glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(SphereInstance),
                        reinterpret_cast<void*>(offsetof(SphereInstance, rgba)));
  if (!instances.empty())
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(instances.size()));
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
  check_gl("sphere drawing");
  return g.read_back(target, scene.width, scene.height);
}

int OsmesaRenderer::max_size() const { return impl_->max_size; }
int OsmesaRenderer::samples() const { return impl_->samples; }
float OsmesaRenderer::max_point_size() const { return impl_->max_point; }
size_t OsmesaRenderer::hidden_spheres() const { return impl_->hidden; }

std::string OsmesaRenderer::description() const {
  return "OSMesa " + impl_->renderer_name + ", discs single-sample, spheres " +
         (impl_->samples > 1 ? std::to_string(impl_->samples) + "x MSAA" : "single-sample") +
         ", point sprites up to " + std::to_string(static_cast<int>(impl_->max_point)) + " px";
}

}  // namespace sphdrop::render
