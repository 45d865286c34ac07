#include "samfov/render/gl_context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES3/gl3.h>

#include <cstdio>
#include <cstring>
#include <memory>

#include "samfov/core/error.hpp"

namespace samfov::render_detail {
namespace {

std::string eglErrorText(const char* call) {
  char buffer[96];
  std::snprintf(buffer, sizeof(buffer), "%s failed (EGL error 0x%04x)", call,
                static_cast<unsigned>(eglGetError()));
  return buffer;
}

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + 1, name)) {
    const bool starts = (p == list || p[-1] == ' ');
    const bool ends = (p[n] == ' ' || p[n] == '\0');
    if (starts && ends) return true;
  }
  return false;
}

}  // namespace

GlContext& GlContext::instance() {
  // Construction is attempted once; a failure is remembered and rethrown to every caller. The
  // context is never destroyed, so renderers that outlive main() can still free their objects.
  static std::string failure;
  static GlContext* context = []() -> GlContext* {
    try {
      return new GlContext();
    } catch (const Error& e) {
      failure = e.what();
      return nullptr;
    }
  }();
  if (!context) throw Error(failure);
  return *context;
}

GlContext::GlContext() {
  const std::string where = "render: headless EGL (surfaceless Mesa platform)";
  const char* client_extensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!hasExtension(client_extensions, "EGL_MESA_platform_surfaceless")) {
    throw Error(where, "EGL_MESA_platform_surfaceless is not available (install libegl-mesa0)");
  }
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) {
    throw Error(where, "eglGetPlatformDisplayEXT is not available");
  }
  EGLDisplay display =
      get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) throw Error(where, eglErrorText("eglGetPlatformDisplayEXT"));
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) {
    throw Error(where, eglErrorText("eglInitialize"));
  }
  const char* display_extensions = eglQueryString(display, EGL_EXTENSIONS);
  if (!hasExtension(display_extensions, "EGL_KHR_surfaceless_context")) {
    throw Error(where, "EGL_KHR_surfaceless_context is not available");
  }
  if (!eglBindAPI(EGL_OPENGL_ES_API)) throw Error(where, eglErrorText("eglBindAPI"));

  EGLConfig config = nullptr;
  if (!hasExtension(display_extensions, "EGL_KHR_no_config_context")) {
    const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_NONE};
    EGLint count = 0;
    if (!eglChooseConfig(display, config_attribs, &config, 1, &count) || count < 1) {
      throw Error(where, eglErrorText("eglChooseConfig (GLES 3)"));
    }
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0,
                                    EGL_NONE};
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (context == EGL_NO_CONTEXT) throw Error(where, eglErrorText("eglCreateContext (GLES 3.0)"));
  display_ = display;
  context_ = context;

  makeCurrent();
  const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  renderer_name_ = renderer != nullptr ? renderer : "unknown";
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture_size_);
  GLint max_renderbuffer = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_renderbuffer);
  if (max_renderbuffer < max_texture_size_) max_texture_size_ = max_renderbuffer;
  GLint num_extensions = 0;
  glGetIntegerv(GL_NUM_EXTENSIONS, &num_extensions);
  for (GLint i = 0; i < num_extensions; ++i) {
    const char* ext = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, i));
    if (ext != nullptr && std::strcmp(ext, "GL_EXT_texture_filter_anisotropic") == 0) {
      has_anisotropic_ = true;
    }
  }
  release();
}

void GlContext::makeCurrent() {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_)) {
    throw Error("render: " + eglErrorText("eglMakeCurrent"));
  }
}

void GlContext::release() {
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

GlScope::GlScope() : context_(GlContext::instance()), lock_(context_.mutex()) {
  context_.makeCurrent();
}

GlScope::~GlScope() { context_.release(); }

void checkGl(const char* what) {
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "GL error 0x%04x", static_cast<unsigned>(error));
    throw Error(std::string("render: ") + what, buffer);
  }
}

namespace {
GLuint compileShader(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetShaderInfoLog(shader, sizeof(log) - 1, nullptr, log);
    glDeleteShader(shader);
    throw Error("render: shader compilation", log);
  }
  return shader;
}
}  // namespace

unsigned int buildProgram(const char* vertex_source, const char* fragment_source) {
  const GLuint vs = compileShader(GL_VERTEX_SHADER, vertex_source);
  const GLuint fs = compileShader(GL_FRAGMENT_SHADER, fragment_source);
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {0};
    glGetProgramInfoLog(program, sizeof(log) - 1, nullptr, log);
    glDeleteProgram(program);
    throw Error("render: program link", log);
  }
  return program;
}

}  // namespace samfov::render_detail
