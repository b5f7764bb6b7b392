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

struct Instance {
  float x, y;
  std::uint8_t rgba[4];
};
static_assert(sizeof(Instance) == 12, "instance layout");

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
    throw std::runtime_error(std::string("disc shader does not compile: ") + log);
  }
  return shader;
}

GLuint link(const char* vertex_source) {
  const GLuint vs = compile(GL_VERTEX_SHADER, vertex_source);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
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
    throw std::runtime_error(std::string("disc shader does not link: ") + log);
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

}  // namespace

struct OsmesaRenderer::Impl {
  OsmesaOptions options;
  OSMesaContext context = nullptr;
  std::array<std::uint8_t, 4 * 4 * 4> dummy{};  // the context's (unused) default framebuffer
  GLuint point_program = 0, quad_program = 0;
  GLuint point_vao = 0, quad_vao = 0, vbo = 0;
  GLuint ms_fbo = 0, ms_rb = 0, fbo = 0, rb = 0;
  int fb_width = 0, fb_height = 0;
  int samples = 1, max_size = 0;
  float max_point = 1.0f;
  std::string renderer_name;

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

  void create_pipeline() {
    point_program = link(kPointVertexShader);
    quad_program = link(kQuadVertexShader);
    glGenBuffers(1, &vbo);
    glGenVertexArrays(1, &point_vao);
    glGenVertexArrays(1, &quad_vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    for (GLuint vao : {point_vao, quad_vao}) {
      glBindVertexArray(vao);
      glEnableVertexAttribArray(0);
      glEnableVertexAttribArray(1);
      glVertexAttribDivisor(0, vao == quad_vao ? 1 : 0);
      glVertexAttribDivisor(1, vao == quad_vao ? 1 : 0);
    }
    glBindVertexArray(0);
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_PROGRAM_POINT_SIZE);
    check_gl("pipeline set-up");
  }

  void release_framebuffers() {
    for (GLuint* f : {&ms_fbo, &fbo})
      if (*f) glDeleteFramebuffers(1, f), *f = 0;
    for (GLuint* r : {&ms_rb, &rb})
      if (*r) glDeleteRenderbuffers(1, r), *r = 0;
  }

  GLuint attach_renderbuffer(GLuint framebuffer, int sample_count, int width, int height) {
    GLuint renderbuffer = 0;
    glGenRenderbuffers(1, &renderbuffer);
    glBindRenderbuffer(GL_RENDERBUFFER, renderbuffer);
    if (sample_count > 1)
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, sample_count, GL_RGBA8, width, height);
    else
      glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, renderbuffer);
    return renderbuffer;
  }

  void ensure_framebuffers(int width, int height) {
    if (width == fb_width && height == fb_height && fbo) return;
    release_framebuffers();
    glGenFramebuffers(1, &fbo);
    rb = attach_renderbuffer(fbo, 1, width, height);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("OSMesa: cannot create a " + std::to_string(width) + "x" +
                               std::to_string(height) + " framebuffer");
    if (samples > 1) {
      glGenFramebuffers(1, &ms_fbo);
      ms_rb = attach_renderbuffer(ms_fbo, samples, width, height);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        // Drivers that report GL_MAX_SAMPLES > 1 but cannot complete it: draw single-sampled.
        glDeleteFramebuffers(1, &ms_fbo);
        glDeleteRenderbuffers(1, &ms_rb);
        ms_fbo = ms_rb = 0;
        samples = 1;
      }
    }
    glGetError();  // an incomplete multisample attempt may leave an error behind
    fb_width = width;
    fb_height = height;
  }

  Batch batch(const DiscScene& s, double half) const {
    Batch b;
    const PlotMapping& m = s.mapping;
    const PixelRect& p = m.rect;
    const double top = s.height;
    const bool points_allowed =
        options.primitive == OsmesaOptions::Primitive::Automatic && 2.0 * half <= max_point;
    const bool single = s.colours.size() == 1;
    b.instances.reserve(s.x.size());
    for (size_t i = 0; i < s.x.size(); ++i) {
      const double wx = m.px(s.x[i]), wy = top - m.py(s.y[i]);  // window: y up
      if (!std::isfinite(wx) || !std::isfinite(wy)) continue;
      // Cull discs that cannot touch the plot rectangle.
      if (wx + half < p.x || wx - half > p.right() || wy + half < top - p.bottom() ||
          wy - half > top - p.y)
        continue;
      const Rgb c = single ? s.colours[0] : s.colours[i];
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

  void set_coverage_mode() {
    if (samples > 1) {  // coverage -> sample mask: order-independent edges, no blending
      glDisable(GL_BLEND);
      glEnable(GL_SAMPLE_ALPHA_TO_COVERAGE);
    } else {
      glDisable(GL_SAMPLE_ALPHA_TO_COVERAGE);
      glEnable(GL_BLEND);
      glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    }
  }

  Image read_back(int width, int height) {
    if (ms_fbo) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, ms_fbo);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo);
      glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
    std::vector<std::uint8_t> rgba(static_cast<size_t>(width) * height * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    glFinish();
    check_gl("read-back");
    Image image(width, height);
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
    impl_->create_pipeline();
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
  g.ensure_framebuffers(scene.width, scene.height);
  const double radius_px = std::max(scene.radius * scene.mapping.pixels_per_unit_x(), kMinDiscRadiusPx);
  const double half = radius_px + 1.0;  // sprite half-size: the disc plus its anti-aliasing ramp
  const Batch batch = g.batch(scene, half);

  glBindFramebuffer(GL_FRAMEBUFFER, g.ms_fbo ? g.ms_fbo : g.fbo);
  glViewport(0, 0, scene.width, scene.height);
  glDisable(GL_SCISSOR_TEST);
  const Rgb bg = scene.background;
  glClearColor(bg.r / 255.0f, bg.g / 255.0f, bg.b / 255.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  const PixelRect& p = scene.mapping.rect;
  glEnable(GL_SCISSOR_TEST);
  glScissor(p.x, scene.height - p.bottom(), p.w, p.h);
  g.set_coverage_mode();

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
  return g.read_back(scene.width, scene.height);
}

int OsmesaRenderer::max_size() const { return impl_->max_size; }
int OsmesaRenderer::samples() const { return impl_->samples; }
float OsmesaRenderer::max_point_size() const { return impl_->max_point; }

std::string OsmesaRenderer::description() const {
  return "OSMesa " + impl_->renderer_name + ", " +
         (impl_->samples > 1 ? std::to_string(impl_->samples) + "x MSAA" : "single-sample") +
         ", point sprites up to " + std::to_string(static_cast<int>(impl_->max_point)) + " px";
}

}  // namespace sphdrop::render
