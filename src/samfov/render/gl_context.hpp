#pragma once
/// @file
/// The process-wide EGL context of the renderer (private to samfov_render). EGL's surfaceless Mesa
/// platform gives a headless GLES 3 context (llvmpipe on CPU machines); all rendering happens in
/// framebuffer objects, never in a window surface.

#include <mutex>
#include <string>

namespace samfov::render_detail {

/// Owns the EGL display and context. One per process: GL objects made by one renderer live in
/// this context, so every GL call of samfov_render runs inside a GlScope.
class GlContext {
 public:
  /// The shared context, created on first use. Throws samfov::Error (naming the EGL call and
  /// the EGL error) if the platform, display or context cannot be created; later calls rethrow it.
  static GlContext& instance();

  std::mutex& mutex() { return mutex_; }
  void makeCurrent();
  void release();
  int maxTextureSize() const { return max_texture_size_; }
  bool hasAnisotropicFiltering() const { return has_anisotropic_; }
  const std::string& rendererName() const { return renderer_name_; }

 private:
  GlContext();
  void* display_ = nullptr;
  void* context_ = nullptr;
  std::mutex mutex_;
  int max_texture_size_ = 0;
  bool has_anisotropic_ = false;
  std::string renderer_name_;
};

/// Locks the shared context and makes it current on this thread for the scope's lifetime.
class GlScope {
 public:
  GlScope();
  ~GlScope();
  GlScope(const GlScope&) = delete;
  GlScope& operator=(const GlScope&) = delete;

 private:
  GlContext& context_;
  std::lock_guard<std::mutex> lock_;
};

/// Throws samfov::Error("render: <what>: GL error 0x...") if glGetError reports an error.
void checkGl(const char* what);

/// Compiles and links a program from GLSL ES 3.00 sources; throws with the info log on failure.
unsigned int buildProgram(const char* vertex_source, const char* fragment_source);

}  // namespace samfov::render_detail
