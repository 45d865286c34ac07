#include "samfov/render/raster_pipeline.hpp"

#include <GLES3/gl3.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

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

const char* kSceneFragmentShader = R"(#version 300 es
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
layout(location = 1) out uvec2 o_depth_label;
void main() {
  vec3 radiance = u_albedo;
  if (u_use_texture == 1) radiance *= texture(u_texture, v_texcoord).r;
  if (u_lit == 1) {
    float lambert = max(dot(normalize(v_normal_C), u_light_C), 0.0);
    radiance *= u_ambient + (1.0 - u_ambient) * lambert;
  }
  o_color = vec4(radiance, 1.0);
  uint label = u_label;
  if (u_inner_margin >= 0.0 && all(greaterThanEqual(v_texcoord, vec2(u_inner_margin))) &&
      all(lessThanEqual(v_texcoord, vec2(1.0 - u_inner_margin)))) {
    label = u_inner_label;
  }
  o_depth_label = uvec2(floatBitsToUint(v_position_C.z), label);
}
)";

const char* kResolveVertexShader = R"(#version 300 es
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(2.0 * p - 1.0, 0.0, 1.0);
}
)";

const char* kResolveFragmentShader = R"(#version 300 es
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
// x: RGB8 packed (r | g << 8 | b << 16), y: float bits of the depth, z: label.
layout(location = 0) out uvec4 o_packed;
uint packColor(vec3 c) {
  uvec3 q = uvec3(floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5));
  return q.r | (q.g << 8) | (q.b << 16);
}
void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  float k = float(u_k);
  vec3 sum = vec3(0.0);
  ivec2 hi;
  if (u_use_map == 0) {
    ivec2 base = pixel * u_k;
    for (int a = 0; a < u_k; ++a) {
      for (int b = 0; b < u_k; ++b) sum += texelFetch(u_color, base + ivec2(a, b), 0).rgb;
    }
    hi = base + ivec2(u_k / 2);
  } else {
    vec2 source = texelFetch(u_map, pixel, 0).rg;
    if (source.x < -1.0e29) {
      o_packed = uvec4(packColor(u_background * u_exposure), 0u, 0u, 0u);
      return;
    }
    vec2 centre = k * (source + 0.5);
    float half_span = 0.5 * (k - 1.0);
    for (int a = 0; a < u_k; ++a) {
      for (int b = 0; b < u_k; ++b) {
        sum += texture(u_color, (centre + vec2(float(a) - half_span, float(b) - half_span)) /
                                    u_hi_size).rgb;
      }
    }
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
  }
  o_packed = uvec4(packColor(sum / (k * k) * u_exposure), texelFetch(u_depth_label, hi, 0).rg, 0u);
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

// Programs, framebuffers and the last lens map; lives as long as the process's context.
class Pipeline {
 public:
  static Pipeline& instance() {
    static Pipeline pipeline;
    return pipeline;
  }

  RenderResult run(const CameraModel& cam, const RenderOptions& options, const FrameSpec& frame,
                   const std::vector<DrawItem>& items);

 private:
  Pipeline();
  const LensMap& lensMap(const CameraModel& cam, bool distort);
  void ensureHiRes(int width, int height);
  void ensureOutput(int width, int height);

  GLuint scene_program_ = 0, resolve_program_ = 0, empty_vao_ = 0;
  GLuint hi_fbo_ = 0, hi_color_ = 0, hi_depth_label_ = 0, hi_depth_ = 0;
  int hi_width_ = 0, hi_height_ = 0;
  GLuint out_fbo_ = 0, out_packed_ = 0;
  int out_width_ = 0, out_height_ = 0;
  GLuint map_texture_ = 0;
  std::unique_ptr<LensMap> map_;
  CameraModel map_camera_;
  bool map_distort_ = false;
};

Pipeline::Pipeline() {
  scene_program_ = buildProgram(kSceneVertexShader, kSceneFragmentShader);
  resolve_program_ = buildProgram(kResolveVertexShader, kResolveFragmentShader);
  glGenVertexArrays(1, &empty_vao_);
  glGenFramebuffers(1, &hi_fbo_);
  glGenFramebuffers(1, &out_fbo_);
  glGenTextures(1, &map_texture_);
  checkGl("pipeline setup");
}

const LensMap& Pipeline::lensMap(const CameraModel& cam, bool distort) {
  if (map_ && map_distort_ == distort && sameIntrinsics(map_camera_, cam)) return *map_;
  map_ = std::make_unique<LensMap>(buildLensMap(cam, distort, std::max(cam.width, cam.height)));
  map_camera_ = cam;
  map_distort_ = distort;
  if (!map_->identity) {
    glBindTexture(GL_TEXTURE_2D, map_texture_);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RG32F, map_->width, map_->height, 0, GL_RG, GL_FLOAT,
                 map_->source.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    checkGl("lens map upload");
  }
  return *map_;
}

void Pipeline::ensureHiRes(int width, int height) {
  if (width == hi_width_ && height == hi_height_) return;
  if (hi_color_ != 0) glDeleteTextures(1, &hi_color_);
  if (hi_depth_label_ != 0) glDeleteTextures(1, &hi_depth_label_);
  if (hi_depth_ != 0) glDeleteRenderbuffers(1, &hi_depth_);
  glGenTextures(1, &hi_color_);
  glBindTexture(GL_TEXTURE_2D, hi_color_);
  glTexStorage2D(GL_TEXTURE_2D, 1, GL_RGBA8, width, height);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glGenTextures(1, &hi_depth_label_);
  glBindTexture(GL_TEXTURE_2D, hi_depth_label_);
  glTexStorage2D(GL_TEXTURE_2D, 1, GL_RG32UI, width, height);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glGenRenderbuffers(1, &hi_depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, hi_depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, hi_fbo_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, hi_color_, 0);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, hi_depth_label_, 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, hi_depth_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw Error(
        "render: supersampled framebuffer " + std::to_string(width) + "x" + std::to_string(height),
        "incomplete");
  }
  checkGl("supersampled framebuffer");
  hi_width_ = width;
  hi_height_ = height;
}

void Pipeline::ensureOutput(int width, int height) {
  if (width == out_width_ && height == out_height_) return;
  if (out_packed_ != 0) glDeleteRenderbuffers(1, &out_packed_);
  glGenRenderbuffers(1, &out_packed_);
  glBindRenderbuffer(GL_RENDERBUFFER, out_packed_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32UI, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, out_fbo_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, out_packed_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw Error("render: output framebuffer", "incomplete");
  }
  checkGl("output framebuffer");
  out_width_ = width;
  out_height_ = height;
}

RenderResult Pipeline::run(const CameraModel& cam, const RenderOptions& options,
                           const FrameSpec& frame, const std::vector<DrawItem>& items) {
  const LensMap& map = lensMap(cam, options.distort);
  const int k = options.supersample;
  const int hi_width = k * map.canvas_width, hi_height = k * map.canvas_height;
  const int max_size = GlContext::instance().maxTextureSize();
  if (hi_width > max_size || hi_height > max_size) {
    throw Error("render: supersample " + std::to_string(k),
                "the supersampled canvas " + std::to_string(hi_width) + "x" +
                    std::to_string(hi_height) + " exceeds GL's limit " + std::to_string(max_size) +
                    "; lower RenderOptions::supersample");
  }
  ensureHiRes(hi_width, hi_height);
  ensureOutput(cam.width, cam.height);

  // Pass 1: the scene on the supersampled pinhole canvas.
  glBindFramebuffer(GL_FRAMEBUFFER, hi_fbo_);
  const GLenum buffers[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
  glDrawBuffers(2, buffers);
  glViewport(0, 0, hi_width, hi_height);
  const GLfloat background[4] = {frame.background.x(), frame.background.y(), frame.background.z(),
                                 1.0f};
  const GLuint no_hit[4] = {0u, 0u, 0u, 0u};
  const GLfloat far_depth = 1.0f;
  glClearBufferfv(GL_COLOR, 0, background);
  glClearBufferuiv(GL_COLOR, 1, no_hit);
  glClearBufferfv(GL_DEPTH, 0, &far_depth);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glUseProgram(scene_program_);
  const Eigen::Matrix4f P =
      projectionMatrix(cam.fx, cam.fy, cam.cx + map.offset_u, cam.cy + map.offset_v,
                       map.canvas_width, map.canvas_height, frame.near_m, frame.far_m);
  auto loc = [this](const char* name) { return glGetUniformLocation(scene_program_, name); };
  glUniformMatrix4fv(loc("u_projection"), 1, GL_FALSE, P.data());
  const Eigen::Vector3f light = frame.light_C.normalized().cast<float>();
  glUniform3fv(loc("u_light_C"), 1, light.data());
  glUniform1f(loc("u_ambient"), frame.ambient);
  glUniform1i(loc("u_texture"), 0);
  for (const DrawItem& item : items) {
    const Eigen::Matrix4f model_view = item.T_C_model.matrix().cast<float>();
    const Eigen::Matrix3f normal_matrix = item.T_C_model.linear().cast<float>();
    glUniformMatrix4fv(loc("u_model_view"), 1, GL_FALSE, model_view.data());
    glUniformMatrix3fv(loc("u_normal_matrix"), 1, GL_FALSE, normal_matrix.data());
    glUniform3fv(loc("u_albedo"), 1, item.albedo.data());
    glUniform1i(loc("u_use_texture"), item.texture != nullptr ? 1 : 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, item.texture != nullptr ? item.texture->id() : 0);
    glUniform1i(loc("u_lit"), item.lit ? 1 : 0);
    glUniform1ui(loc("u_label"), item.label);
    glUniform1f(loc("u_inner_margin"), item.inner_margin);
    glUniform1ui(loc("u_inner_label"), item.inner_label);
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

  // Pass 2: lens remap + box filter + exposure, at the output resolution.
  glBindFramebuffer(GL_FRAMEBUFFER, out_fbo_);
  glDrawBuffers(1, buffers);
  glViewport(0, 0, cam.width, cam.height);
  glDisable(GL_DEPTH_TEST);
  glUseProgram(resolve_program_);
  auto rloc = [this](const char* name) { return glGetUniformLocation(resolve_program_, name); };
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, hi_color_);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, hi_depth_label_);
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, map_texture_);
  glUniform1i(rloc("u_color"), 0);
  glUniform1i(rloc("u_depth_label"), 1);
  glUniform1i(rloc("u_map"), 2);
  glUniform1i(rloc("u_use_map"), map.identity ? 0 : 1);
  glUniform1i(rloc("u_k"), k);
  glUniform2f(rloc("u_hi_size"), static_cast<float>(hi_width), static_cast<float>(hi_height));
  glUniform2i(rloc("u_hi_max"), hi_width - 1, hi_height - 1);
  glUniform1f(rloc("u_exposure"), static_cast<float>(options.exposure));
  glUniform3fv(rloc("u_background"), 1, frame.background.data());
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  checkGl("resolve pass");

  // Read back (one RGBA32UI buffer, read in its own format: no conversion).
  const std::size_t n = static_cast<std::size_t>(cam.width) * cam.height;
  std::vector<GLuint> packed(4 * n);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glReadPixels(0, 0, cam.width, cam.height, GL_RGBA_INTEGER, GL_UNSIGNED_INT, packed.data());
  checkGl("readback");
  glBindFramebuffer(GL_FRAMEBUFFER, 0);

  RenderResult result;
  result.width = cam.width;
  result.height = cam.height;
  result.depth_m.resize(n);
  result.labels.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    float z;
    std::memcpy(&z, &packed[4 * i + 1], sizeof(float));
    result.depth_m[i] = z;
    result.labels[i] = static_cast<std::uint16_t>(packed[4 * i + 2]);
  }
  applySensorEffects(packed.data(), 4, cam.width, cam.height, options, &result);
  return result;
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

RenderResult rasterize(const CameraModel& cam, const RenderOptions& options, const FrameSpec& frame,
                       const std::vector<DrawItem>& items) {
  return Pipeline::instance().run(cam, options, frame, items);
}

}  // namespace samfov::render_detail
