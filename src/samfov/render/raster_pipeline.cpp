#include "samfov/render/raster_pipeline.hpp"

#include <GLES3/gl3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "samfov/core/error.hpp"
#include "samfov/perception/camera_model.hpp"
#include "samfov/render/gl_context.hpp"
#include "samfov/render/image_effects.hpp"
#include "samfov/render/lens_map.hpp"

#ifndef GL_TEXTURE_MAX_ANISOTROPY_EXT
#define GL_TEXTURE_MAX_ANISOTROPY_EXT 0x84FE
#endif

namespace samfov::render_detail {
namespace {

const char* kSceneVertexShader = R"(#version 300 es
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_texcoord;
uniform mat4 u_projection;
uniform mat4 u_model_view;
uniform mat3 u_normal_matrix;
out vec3 v_position_C;
out vec3 v_normal_C;
out vec2 v_texcoord;
void main() {
  vec4 p = u_model_view * vec4(a_position, 1.0);
  v_position_C = p.xyz;
  v_normal_C = u_normal_matrix * a_normal;
  v_texcoord = a_texcoord;
  gl_Position = u_projection * p;
}
)";

// Compiled twice: GROUND_TRUTH 1 also writes (z_C, label) to attachment 1; 0 writes colour only.
const char* kSceneFragmentShader = R"(
precision highp float;
precision highp int;
precision highp sampler2D;
in vec3 v_position_C;
in vec3 v_normal_C;
in vec2 v_texcoord;
uniform vec3 u_albedo;
uniform int u_use_texture;
uniform sampler2D u_texture;
uniform int u_lit;
uniform vec3 u_light_C;
uniform float u_ambient;
uniform uint u_label;
uniform float u_inner_margin;
uniform uint u_inner_label;
layout(location = 0) out vec4 o_color;
#if GROUND_TRUTH
layout(location = 1) out uvec2 o_depth_label;
#endif
void main() {
  vec3 radiance = u_albedo;
  if (u_use_texture == 1) radiance *= texture(u_texture, v_texcoord).r;
  if (u_lit == 1) {
    float lambert = max(dot(normalize(v_normal_C), u_light_C), 0.0);
    radiance *= u_ambient + (1.0 - u_ambient) * lambert;
  }
  o_color = vec4(radiance, 1.0);
#if GROUND_TRUTH
  uint label = u_label;
  if (u_inner_margin >= 0.0 && all(greaterThanEqual(v_texcoord, vec2(u_inner_margin))) &&
      all(lessThanEqual(v_texcoord, vec2(1.0 - u_inner_margin)))) {
    label = u_inner_label;
  }
  o_depth_label = uvec2(floatBitsToUint(v_position_C.z), label);
#endif
}
)";

const char* kResolveVertexShader = R"(#version 300 es
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)";

// Compiled twice. GROUND_TRUTH 1: RGBA32UI output, x: RGB8 packed (r | g << 8 | b << 16), y:
// float bits of the depth, z: label. GROUND_TRUTH 0: RGBA8 colour only, holding exactly the same
// 8-bit values (q / 255 converts back to q under any rounding).
const char* kResolveFragmentShader = R"(
precision highp float;
precision highp int;
precision highp sampler2D;  // samplers default to lowp: the RG32F lens map would lose bits
precision highp usampler2D;
uniform sampler2D u_color;
uniform usampler2D u_depth_label;
uniform sampler2D u_map;
uniform int u_use_map;
uniform int u_k;
uniform vec2 u_hi_size;
uniform ivec2 u_hi_max;
uniform float u_exposure;
uniform vec3 u_background;
#if GROUND_TRUTH
layout(location = 0) out uvec4 o_packed;
uint packColor(vec3 c) {
  uvec3 q = uvec3(floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5));
  return q.r | (q.g << 8) | (q.b << 16);
}
#else
layout(location = 0) out vec4 o_color;
vec4 quantisedColor(vec3 c) { return vec4(floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5) / 255.0, 1.0); }
#endif
void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  float k = float(u_k);
  vec3 sum = vec3(0.0);
#if GROUND_TRUTH
  ivec2 hi;
#endif
  if (u_use_map == 0) {
    ivec2 base = pixel * u_k;
    for (int a = 0; a < u_k; ++a) {
      for (int b = 0; b < u_k; ++b) sum += texelFetch(u_color, base + ivec2(a, b), 0).rgb;
    }
#if GROUND_TRUTH
    hi = base + ivec2(u_k / 2);
#endif
  } else {
    vec2 source = texelFetch(u_map, pixel, 0).rg;
    if (source.x < -1.0e29) {
#if GROUND_TRUTH
      o_packed = uvec4(packColor(u_background * u_exposure), 0u, 0u, 0u);
#else
      o_color = quantisedColor(u_background * u_exposure);
#endif
      return;
    }
    vec2 centre = k * (source + 0.5);
    float half_span = 0.5 * (k - 1.0);
    for (int a = 0; a < u_k; ++a) {
      for (int b = 0; b < u_k; ++b) {
        sum += textureLod(u_color, (centre + vec2(float(a) - half_span, float(b) - half_span)) /
                                    u_hi_size, 0.0).rgb;
      }
    }
#if GROUND_TRUTH
    hi = clamp(ivec2(floor(centre)), ivec2(0), u_hi_max);
    // Label: the texel containing the ray's location. Depth: inverse depth (affine in the image
    // on a plane) interpolated bilinearly when the four neighbours show the same surface.
    uvec2 nearest = texelFetch(u_depth_label, hi, 0).rg;
    vec2 q = centre - 0.5;
    vec2 f = floor(q);
    vec2 w = q - f;
    ivec2 i0 = clamp(ivec2(f), ivec2(0), u_hi_max);
    ivec2 i1 = clamp(ivec2(f) + 1, ivec2(0), u_hi_max);
    uvec2 s00 = texelFetch(u_depth_label, i0, 0).rg;
    uvec2 s10 = texelFetch(u_depth_label, ivec2(i1.x, i0.y), 0).rg;
    uvec2 s01 = texelFetch(u_depth_label, ivec2(i0.x, i1.y), 0).rg;
    uvec2 s11 = texelFetch(u_depth_label, i1, 0).rg;
    uvec2 depth_label = nearest;
    if (s00.y == nearest.y && s10.y == nearest.y && s01.y == nearest.y && s11.y == nearest.y) {
      vec4 z = vec4(uintBitsToFloat(s00.x), uintBitsToFloat(s10.x), uintBitsToFloat(s01.x),
                    uintBitsToFloat(s11.x));
      if (all(greaterThan(z, vec4(0.0)))) {
        vec4 inv = 1.0 / z;
        float inv_z = mix(mix(inv.x, inv.y, w.x), mix(inv.z, inv.w, w.x), w.y);
        depth_label = uvec2(floatBitsToUint(1.0 / inv_z), nearest.y);
      }
    }
    o_packed = uvec4(packColor(sum / (k * k) * u_exposure), depth_label, 0u);
    return;
#endif
  }
#if GROUND_TRUTH
  o_packed = uvec4(packColor(sum / (k * k) * u_exposure), texelFetch(u_depth_label, hi, 0).rg, 0u);
#else
  o_color = quantisedColor(sum / (k * k) * u_exposure);
#endif
}
)";

// OpenGL projection of the canvas camera (see raster_pipeline.hpp): window x = k (u + 0.5),
// window y = k (v + 0.5), with u = fx X/Z + cx_canvas, v = fy Y/Z + cy_canvas.
Eigen::Matrix4f projectionMatrix(double fx, double fy, double cx, double cy, int width, int height,
                                 double near_m, double far_m) {
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * fx / width;
  P(0, 2) = 2.0 * (cx + 0.5) / width - 1.0;
  P(1, 1) = 2.0 * fy / height;
  P(1, 2) = 2.0 * (cy + 0.5) / height - 1.0;
  P(2, 2) = (far_m + near_m) / (far_m - near_m);
  P(2, 3) = -2.0 * far_m * near_m / (far_m - near_m);
  P(3, 2) = 1.0;
  return P.cast<float>();
}

bool sameIntrinsics(const CameraModel& a, const CameraModel& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.distortion == b.distortion;
}

std::string withGroundTruth(const char* source, bool ground_truth) {
  return std::string("#version 300 es\n#define GROUND_TRUTH ") + (ground_truth ? "1" : "0") +
         source;
}

// Caches: lens maps per camera, supersampled and output framebuffers per size (a mission
// alternates cameras every frame; rebuilding a map costs ~100 ms and reallocating a framebuffer
// touches all of its pages again). Least recently used entries are evicted beyond these sizes.
constexpr std::size_t kMaxLensMaps = 6;
constexpr std::size_t kMaxHiResTargets = 4;
constexpr std::size_t kMaxOutputTargets = 6;
constexpr std::size_t kHiResBudgetBytes = std::size_t{384} << 20;

// Programs, framebuffers, lens maps and readback buffers; lives as long as the process's context.
class Pipeline {
 public:
  static Pipeline& instance() {
    static Pipeline pipeline;
    return pipeline;
  }

  void run(const CameraModel& cam, const RenderOptions& options, const FrameSpec& frame,
           const std::vector<DrawItem>& items, RenderResult* result);

 private:
  struct SceneProgram {
    GLuint id = 0;
    GLint projection = -1, model_view = -1, normal_matrix = -1, albedo = -1, use_texture = -1,
          texture = -1, lit = -1, light = -1, ambient = -1, label = -1, inner_margin = -1,
          inner_label = -1;
  };
  struct ResolveProgram {
    GLuint id = 0;
    GLint color = -1, depth_label = -1, map = -1, use_map = -1, k = -1, hi_size = -1, hi_max = -1,
          exposure = -1, background = -1;
  };
  struct LensMapEntry {
    CameraModel camera;
    bool distort = false;
    LensMap map;
    GLuint texture = 0;
    std::unique_ptr<RemapTable> remap;  // built on first use by the CPU remap
    std::uint64_t last_use = 0;
  };
  // Supersampled canvas: colour, (z, label) when ground_truth, depth buffer.
  struct HiResTarget {
    int width = 0, height = 0;
    bool ground_truth = false;
    GLuint fbo = 0, color = 0, depth_label = 0, depth = 0;
    std::uint64_t last_use = 0;
    std::size_t bytes() const {
      return static_cast<std::size_t>(width) * height * (ground_truth ? 16 : 8);
    }
  };
  // Output: RGBA32UI (packed colour, depth, label) with ground truth, else RGBA8 colour.
  struct OutputTarget {
    int width = 0, height = 0;
    bool ground_truth = false;
    GLuint fbo = 0, buffer = 0;
    std::uint64_t last_use = 0;
  };

  Pipeline();
  LensMapEntry& lensMap(const CameraModel& cam, bool distort);
  const HiResTarget& hiRes(int width, int height, bool ground_truth);
  const OutputTarget& output(int width, int height, bool ground_truth);
  static void release(HiResTarget* target);
  static void release(OutputTarget* target);

  SceneProgram scene_[2];
  ResolveProgram resolve_[2];
  GLuint empty_vao_ = 0;
  std::uint64_t clock_ = 0;  // use counter of the caches
  std::vector<std::unique_ptr<LensMapEntry>> maps_;
  std::vector<HiResTarget> hi_targets_;
  std::vector<OutputTarget> out_targets_;
  // Readback and effects buffers, reused by every frame.
  std::vector<GLuint> packed_;
  std::vector<std::uint8_t> canvas_, rgba8_;
  EffectsScratch effects_;
};

Pipeline::Pipeline() {
  for (int gt = 0; gt < 2; ++gt) {
    SceneProgram& p = scene_[gt];
    p.id = buildProgram(kSceneVertexShader, withGroundTruth(kSceneFragmentShader, gt).c_str());
    auto loc = [&p](const char* name) { return glGetUniformLocation(p.id, name); };
    p.projection = loc("u_projection");
    p.model_view = loc("u_model_view");
    p.normal_matrix = loc("u_normal_matrix");
    p.albedo = loc("u_albedo");
    p.use_texture = loc("u_use_texture");
    p.texture = loc("u_texture");
    p.lit = loc("u_lit");
    p.light = loc("u_light_C");
    p.ambient = loc("u_ambient");
    p.label = loc("u_label");
    p.inner_margin = loc("u_inner_margin");
    p.inner_label = loc("u_inner_label");
    ResolveProgram& r = resolve_[gt];
    r.id = buildProgram(kResolveVertexShader, withGroundTruth(kResolveFragmentShader, gt).c_str());
    auto rloc = [&r](const char* name) { return glGetUniformLocation(r.id, name); };
    r.color = rloc("u_color");
    r.depth_label = rloc("u_depth_label");
    r.map = rloc("u_map");
    r.use_map = rloc("u_use_map");
    r.k = rloc("u_k");
    r.hi_size = rloc("u_hi_size");
    r.hi_max = rloc("u_hi_max");
    r.exposure = rloc("u_exposure");
    r.background = rloc("u_background");
  }
  glGenVertexArrays(1, &empty_vao_);
  checkGl("pipeline setup");
}

Pipeline::LensMapEntry& Pipeline::lensMap(const CameraModel& cam, bool distort) {
  for (const std::unique_ptr<LensMapEntry>& entry : maps_) {
    if (entry->distort == distort && sameIntrinsics(entry->camera, cam)) {
      entry->last_use = ++clock_;
      return *entry;
    }
  }
  if (maps_.size() >= kMaxLensMaps) {
    auto oldest = std::min_element(maps_.begin(), maps_.end(), [](const auto& a, const auto& b) {
      return a->last_use < b->last_use;
    });
    if ((*oldest)->texture != 0) glDeleteTextures(1, &(*oldest)->texture);
    maps_.erase(oldest);
  }
  auto entry = std::make_unique<LensMapEntry>();
  entry->map = buildLensMap(cam, distort, std::max(cam.width, cam.height));
  entry->camera = cam;
  entry->distort = distort;
  if (!entry->map.identity) {
    glGenTextures(1, &entry->texture);
    glBindTexture(GL_TEXTURE_2D, entry->texture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RG32F, entry->map.width, entry->map.height, 0, GL_RG,
                 GL_FLOAT, entry->map.source.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    checkGl("lens map upload");
  }
  entry->last_use = ++clock_;
  maps_.push_back(std::move(entry));
  return *maps_.back();
}

void Pipeline::release(HiResTarget* t) {
  glDeleteFramebuffers(1, &t->fbo);
  glDeleteTextures(1, &t->color);
  if (t->depth_label != 0) glDeleteTextures(1, &t->depth_label);
  glDeleteRenderbuffers(1, &t->depth);
}

void Pipeline::release(OutputTarget* t) {
  glDeleteFramebuffers(1, &t->fbo);
  glDeleteRenderbuffers(1, &t->buffer);
}

const Pipeline::HiResTarget& Pipeline::hiRes(int width, int height, bool ground_truth) {
  for (HiResTarget& t : hi_targets_) {
    if (t.width == width && t.height == height && t.ground_truth == ground_truth) {
      t.last_use = ++clock_;
      return t;
    }
  }
  HiResTarget t;
  t.width = width;
  t.height = height;
  t.ground_truth = ground_truth;
  // Evict the least recently used canvases beyond the count or the memory budget.
  auto total_bytes = [this] {
    std::size_t sum = 0;
    for (const HiResTarget& h : hi_targets_) sum += h.bytes();
    return sum;
  };
  while (!hi_targets_.empty() && (hi_targets_.size() >= kMaxHiResTargets ||
                                  total_bytes() + t.bytes() > kHiResBudgetBytes)) {
    auto oldest = std::min_element(
        hi_targets_.begin(), hi_targets_.end(),
        [](const HiResTarget& a, const HiResTarget& b) { return a.last_use < b.last_use; });
    release(&*oldest);
    hi_targets_.erase(oldest);
  }
  glGenFramebuffers(1, &t.fbo);
  glGenTextures(1, &t.color);
  glBindTexture(GL_TEXTURE_2D, t.color);
  glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, width, height);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  if (ground_truth) {
    glGenTextures(1, &t.depth_label);
    glBindTexture(GL_TEXTURE_2D, t.depth_label);
    glTexStorage2D(GL_TEXTURE_2D, 1, GL_RG32UI, width, height);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  }
  glGenRenderbuffers(1, &t.depth);
  glBindRenderbuffer(GL_RENDERBUFFER, t.depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, t.color, 0);
  if (ground_truth) {
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, t.depth_label, 0);
  }
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth);
  const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (!complete) {
    release(&t);
    throw Error(
        "render: supersampled framebuffer " + std::to_string(width) + "x" + std::to_string(height),
        "incomplete");
  }
  checkGl("supersampled framebuffer");
  t.last_use = ++clock_;
  hi_targets_.push_back(t);
  return hi_targets_.back();
}

const Pipeline::OutputTarget& Pipeline::output(int width, int height, bool ground_truth) {
  for (OutputTarget& t : out_targets_) {
    if (t.width == width && t.height == height && t.ground_truth == ground_truth) {
      t.last_use = ++clock_;
      return t;
    }
  }
  if (out_targets_.size() >= kMaxOutputTargets) {
    auto oldest = std::min_element(
        out_targets_.begin(), out_targets_.end(),
        [](const OutputTarget& a, const OutputTarget& b) { return a.last_use < b.last_use; });
    release(&*oldest);
    out_targets_.erase(oldest);
  }
  OutputTarget t;
  t.width = width;
  t.height = height;
  t.ground_truth = ground_truth;
  glGenFramebuffers(1, &t.fbo);
  glGenRenderbuffers(1, &t.buffer);
  glBindRenderbuffer(GL_RENDERBUFFER, t.buffer);
  glRenderbufferStorage(GL_RENDERBUFFER, ground_truth ? GL_RGBA32UI : GL_RGBA8, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t.buffer);
  const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (!complete) {
    release(&t);
    throw Error("render: output framebuffer", "incomplete");
  }
  checkGl("output framebuffer");
  t.last_use = ++clock_;
  out_targets_.push_back(t);
  return out_targets_.back();
}

void Pipeline::run(const CameraModel& cam, const RenderOptions& options, const FrameSpec& frame,
                   const std::vector<DrawItem>& items, RenderResult* result) {
  LensMapEntry& lens = lensMap(cam, options.distort);
  const LensMap& map = lens.map;
  const int k = options.supersample;
  const int hi_width = k * map.canvas_width, hi_height = k * map.canvas_height;
  const int max_size = GlContext::instance().maxTextureSize();
  if (hi_width > max_size || hi_height > max_size) {
    throw Error("render: supersample " + std::to_string(k),
                "the supersampled canvas " + std::to_string(hi_width) + "x" +
                    std::to_string(hi_height) + " exceeds GL's limit " + std::to_string(max_size) +
                    "; lower RenderOptions::supersample");
  }
  const bool gt = options.want_depth || options.want_labels;
  // RenderOptions::fast_remap: the lens remap runs on the CPU from a precomputed table (llvmpipe
  // takes ~20 ns a pixel for a full-screen resolve pass, the table ~4 ns).
  const bool cpu_remap =
      options.fast_remap && k == 1 && map.canvas_width >= 2 && map.canvas_height >= 2;
  const HiResTarget& hi = hiRes(hi_width, hi_height, gt);

  // Pass 1: the scene on the supersampled pinhole canvas.
  glBindFramebuffer(GL_FRAMEBUFFER, hi.fbo);
  const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(gt ? 2 : 1, buffers);
  glViewport(0, 0, hi_width, hi_height);
  const GLfloat background[4] = {frame.background.x(), frame.background.y(), frame.background.z(),
                                 1.0f};
  const GLuint no_hit[4] = {0u, 0u, 0u, 0u};
  const GLfloat far_depth = 1.0f;
  glClearBufferfv(GL_COLOR, 0, background);
  if (gt) glClearBufferuiv(GL_COLOR, 1, no_hit);
  glClearBufferfv(GL_DEPTH, 0, &far_depth);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  const SceneProgram& sp = scene_[gt ? 1 : 0];
  glUseProgram(sp.id);
  const Eigen::Matrix4f P =
      projectionMatrix(cam.fx, cam.fy, cam.cx + map.offset_u, cam.cy + map.offset_v,
                       map.canvas_width, map.canvas_height, frame.near_m, frame.far_m);
  glUniformMatrix4fv(sp.projection, 1, GL_FALSE, P.data());
  const Eigen::Vector3f light = frame.light_C.normalized().cast<float>();
  glUniform3fv(sp.light, 1, light.data());
  glUniform1f(sp.ambient, frame.ambient);
  glUniform1i(sp.texture, 0);
  for (const DrawItem& item : items) {
    const Eigen::Matrix4f model_view = item.T_C_model.matrix().cast<float>();
    const Eigen::Matrix3f normal_matrix = item.T_C_model.linear().cast<float>();
    glUniformMatrix4fv(sp.model_view, 1, GL_FALSE, model_view.data());
    glUniformMatrix3fv(sp.normal_matrix, 1, GL_FALSE, normal_matrix.data());
    glUniform3fv(sp.albedo, 1, item.albedo.data());
    glUniform1i(sp.use_texture, item.texture != nullptr ? 1 : 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, item.texture != nullptr ? item.texture->id() : 0);
    glUniform1i(sp.lit, item.lit ? 1 : 0);
    glUniform1ui(sp.label, item.label);
    glUniform1f(sp.inner_margin, item.inner_margin);
    glUniform1ui(sp.inner_label, item.inner_label);
    if (item.push_back) {
      glEnable(GL_POLYGON_OFFSET_FILL);
      glPolygonOffset(1.0f, 4.0f);
    } else {
      glDisable(GL_POLYGON_OFFSET_FILL);
    }
    item.mesh->draw();
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
  checkGl("scene pass");

  const std::size_t n = static_cast<std::size_t>(cam.width) * cam.height;
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  if (cpu_remap) {
    const std::size_t texels = static_cast<std::size_t>(hi_width) * hi_height;
    canvas_.resize(4 * texels);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, hi_width, hi_height, GL_RGBA, GL_UNSIGNED_BYTE, canvas_.data());
    if (gt) {
      packed_.resize(4 * texels);
      glReadBuffer(GL_COLOR_ATTACHMENT1);
      glReadPixels(0, 0, hi_width, hi_height, GL_RGBA_INTEGER, GL_UNSIGNED_INT, packed_.data());
    }
    checkGl("canvas readback");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (!lens.remap) lens.remap = std::make_unique<RemapTable>(buildRemapTable(map));
    rgba8_.resize(4 * n);
    remapRgba8(canvas_.data(), *lens.remap, static_cast<float>(options.exposure),
               frame.background.data(), rgba8_.data());
  } else {
    // Pass 2: lens remap + box filter + exposure, at the output resolution.
    const OutputTarget& out = output(cam.width, cam.height, gt);
    glBindFramebuffer(GL_FRAMEBUFFER, out.fbo);
    glDrawBuffers(1, buffers);
    glViewport(0, 0, cam.width, cam.height);
    glDisable(GL_DEPTH_TEST);
    const ResolveProgram& rp = resolve_[gt ? 1 : 0];
    glUseProgram(rp.id);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, hi.color);
    glActiveTexture(GL_TEXTURE1);
    glBindTexture(GL_TEXTURE_2D, hi.depth_label);
    glActiveTexture(GL_TEXTURE2);
    glBindTexture(GL_TEXTURE_2D, lens.texture);
    glUniform1i(rp.color, 0);
    glUniform1i(rp.depth_label, 1);
    glUniform1i(rp.map, 2);
    glUniform1i(rp.use_map, map.identity ? 0 : 1);
    glUniform1i(rp.k, k);
    glUniform2f(rp.hi_size, static_cast<float>(hi_width), static_cast<float>(hi_height));
    glUniform2i(rp.hi_max, hi_width - 1, hi_height - 1);
    glUniform1f(rp.exposure, static_cast<float>(options.exposure));
    glUniform3fv(rp.background, 1, frame.background.data());
    glBindVertexArray(empty_vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindVertexArray(0);
    glActiveTexture(GL_TEXTURE0);
    checkGl("resolve pass");

    // Read back in the buffer's own format (no conversion) into the reused buffers.
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    if (gt) {
      packed_.resize(4 * n);
      glReadPixels(0, 0, cam.width, cam.height, GL_RGBA_INTEGER, GL_UNSIGNED_INT, packed_.data());
    } else {
      rgba8_.resize(4 * n);
      glReadPixels(0, 0, cam.width, cam.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba8_.data());
    }
    checkGl("readback");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  result->width = cam.width;
  result->height = cam.height;
  if (options.want_depth) {
    result->depth_m.resize(n);
  } else {
    result->depth_m.clear();
  }
  if (options.want_labels) {
    result->labels.resize(n);
  } else {
    result->labels.clear();
  }
  if (cpu_remap) {
    if (gt) {
      remapGroundTruth(packed_.data(), 4, *lens.remap, map.identity,
                       options.want_depth ? result->depth_m.data() : nullptr,
                       options.want_labels ? result->labels.data() : nullptr);
    }
  } else {
    if (options.want_depth) {
      for (std::size_t i = 0; i < n; ++i) {
        std::memcpy(&result->depth_m[i], &packed_[4 * i + 1], sizeof(float));
      }
    }
    if (options.want_labels) {
      for (std::size_t i = 0; i < n; ++i) {
        result->labels[i] = static_cast<std::uint16_t>(packed_[4 * i + 2]);
      }
    }
  }
  if (gt && !cpu_remap) {
    applySensorEffects(packed_.data(), 4, cam.width, cam.height, options, result, &effects_);
  } else {
    applySensorEffects(rgba8_.data(), cam.width, cam.height, options, result, &effects_);
  }
}

}  // namespace

GpuMesh::GpuMesh(const MeshData& mesh) : index_count_(static_cast<int>(mesh.indices.size())) {
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glGenBuffers(1, &ibo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.vertices.size() * sizeof(float)),
               mesh.vertices.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t)),
               mesh.indices.data(), GL_STATIC_DRAW);
  const GLsizei stride = 8 * sizeof(float);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(0));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(6 * sizeof(float)));
  glBindVertexArray(0);
  checkGl("mesh upload");
}

GpuMesh::~GpuMesh() {
  glDeleteBuffers(1, &vbo_);
  glDeleteBuffers(1, &ibo_);
  glDeleteVertexArrays(1, &vao_);
}

void GpuMesh::draw() const {
  glBindVertexArray(vao_);
  glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
  glBindVertexArray(0);
}

GpuTexture::GpuTexture(int width, int height, const std::uint8_t* gray, bool smooth) {
  glGenTextures(1, &id_);
  glBindTexture(GL_TEXTURE_2D, id_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, width, height, 0, GL_RED, GL_UNSIGNED_BYTE, gray);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  if (smooth) {
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    if (GlContext::instance().hasAnisotropicFiltering()) {
      glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MAX_ANISOTROPY_EXT, 8.0f);
    }
  } else {
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  }
  checkGl("texture upload");
}

GpuTexture::~GpuTexture() { glDeleteTextures(1, &id_); }

void validateCameraAndOptions(const CameraModel& cam, const RenderOptions& options) {
  const std::string where = "render: camera '" + cam.name + "'";
  if (cam.width <= 0 || cam.height <= 0 || cam.width > 8192 || cam.height > 8192) {
    throw Error(where, "image size " + std::to_string(cam.width) + "x" +
                           std::to_string(cam.height) + ", expected 1..8192 per side");
  }
  if (!(std::isfinite(cam.fx) && std::isfinite(cam.fy) && cam.fx > 0.0 && cam.fy > 0.0)) {
    throw Error(where, "expected finite positive fx, fy");
  }
  if (!(std::isfinite(cam.cx) && std::isfinite(cam.cy)))
    throw Error(where, "expected finite cx, cy");
  for (double d : cam.distortion) {
    if (!std::isfinite(d)) throw Error(where, "expected finite distortion coefficients");
  }
  if (options.supersample < 1 || options.supersample > 8) {
    throw Error("render: RenderOptions::supersample",
                "expected 1..8, got " + std::to_string(options.supersample));
  }
  if (!(std::isfinite(options.exposure) && options.exposure >= 0.0)) {
    throw Error("render: RenderOptions::exposure", "expected a finite value >= 0");
  }
  if (!(std::isfinite(options.noise_std) && options.noise_std >= 0.0)) {
    throw Error("render: RenderOptions::noise_std", "expected a finite value >= 0");
  }
  if (!(std::isfinite(options.motion_blur_px) && options.motion_blur_px >= 0.0 &&
        options.motion_blur_px <= 200.0)) {
    throw Error("render: RenderOptions::motion_blur_px", "expected 0..200 px");
  }
  if (!std::isfinite(options.motion_blur_angle_rad)) {
    throw Error("render: RenderOptions::motion_blur_angle_rad", "expected a finite angle");
  }
}

void rasterize(const CameraModel& cam, const RenderOptions& options, const FrameSpec& frame,
               const std::vector<DrawItem>& items, RenderResult* result) {
  Pipeline::instance().run(cam, options, frame, items, result);
}

}  // namespace samfov::render_detail
