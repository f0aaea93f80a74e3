#include "render/gl_offscreen.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <algorithm>
#include <stdexcept>

namespace normpack::render {

std::unique_ptr<GlContext> GlContext::open(std::string& why) {
  auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  EGLDisplay display =
      get_display ? get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr) : EGL_NO_DISPLAY;
  EGLint major = 0, minor = 0;
  if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor)) {
    why = "no EGL display (Mesa's surfaceless platform: Debian libegl-mesa0, libgl1-mesa-dri)";
    return nullptr;
  }
  const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT,
                                      EGL_NONE};
  EGLConfig config;
  EGLint configs = 0;
  const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0, EGL_NONE};
  EGLContext context = EGL_NO_CONTEXT;
  if (eglBindAPI(EGL_OPENGL_ES_API) && eglChooseConfig(display, config_attributes, &config, 1, &configs) && configs)
    context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
  if (context == EGL_NO_CONTEXT || !eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
    eglTerminate(display);
    why = "EGL has no surfaceless OpenGL ES 3.0 context";
    return nullptr;
  }
  std::unique_ptr<GlContext> c(new GlContext);
  c->display_ = display;
  c->context_ = context;
  return c;
}

// The display is left initialised: eglTerminate unloads Mesa's driver,
// which leaves allocations behind that LeakSanitizer reports (and cannot
// name, the driver being gone); EGL shares one display per process anyway.
GlContext::~GlContext() {
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(display_, context_);
}

std::string GlContext::renderer() const { return reinterpret_cast<const char*>(glGetString(GL_RENDERER)); }

namespace {

GLuint compile(GLenum type, const std::string& source) {
  const GLuint s = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw std::runtime_error(std::string(type == GL_VERTEX_SHADER ? "vertex" : "fragment") +
                             " shader did not compile: " + log);
  }
  return s;
}

}  // namespace

GLuint link_program(const std::string& vertex_source, const std::string& fragment_source) {
  const GLuint vertex = compile(GL_VERTEX_SHADER, vertex_source);
  GLuint fragment = 0;
  try {
    fragment = compile(GL_FRAGMENT_SHADER, fragment_source);
  } catch (...) {
    glDeleteShader(vertex);
    throw;
  }
  const GLuint p = glCreateProgram();
  glAttachShader(p, vertex);
  glAttachShader(p, fragment);
  glLinkProgram(p);
  glDeleteShader(vertex);  // only flagged: the program keeps them
  glDeleteShader(fragment);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    glDeleteProgram(p);
    throw std::runtime_error(std::string("program did not link: ") + log);
  }
  return p;
}

GLuint upload_words_texture(std::span<const std::uint32_t> words, std::uint32_t texture_width, int unit) {
  if (words.empty()) return 0;
  const std::size_t rows = (words.size() + texture_width - 1) / texture_width;
  std::vector<std::uint32_t> texels(texture_width * rows, 0);
  std::copy(words.begin(), words.end(), texels.begin());
  GLuint texture = 0;
  glGenTextures(1, &texture);
  glActiveTexture(GL_TEXTURE0 + unit);
  glBindTexture(GL_TEXTURE_2D, texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R32UI, static_cast<GLsizei>(texture_width), static_cast<GLsizei>(rows), 0,
               GL_RED_INTEGER, GL_UNSIGNED_INT, texels.data());
  // Integer textures are incomplete with any filtering but nearest.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return texture;
}

OffscreenTarget::OffscreenTarget(int width, int height) : width_(width), height_(height) {
  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glGenRenderbuffers(1, &colour_);
  glBindRenderbuffer(GL_RENDERBUFFER, colour_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
  glGenRenderbuffers(1, &depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    this->~OffscreenTarget();
    throw std::runtime_error("OpenGL ES framebuffer of " + std::to_string(width) + "x" + std::to_string(height) +
                             " is incomplete");
  }
}

OffscreenTarget::~OffscreenTarget() {
  if (depth_) glDeleteRenderbuffers(1, &depth_);
  if (colour_) glDeleteRenderbuffers(1, &colour_);
  if (fbo_) glDeleteFramebuffers(1, &fbo_);
  depth_ = colour_ = fbo_ = 0;
}

void OffscreenTarget::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, width_, height_);
}

std::vector<std::uint8_t> OffscreenTarget::read_rgba() const {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  const std::size_t row = 4 * static_cast<std::size_t>(width_);
  std::vector<std::uint8_t> bottom_up(row * height_);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, bottom_up.data());
  if (const GLenum e = glGetError(); e != GL_NO_ERROR)
    throw std::runtime_error("OpenGL ES error " + std::to_string(e) + " while rendering");
  std::vector<std::uint8_t> top_down(bottom_up.size());
  for (int y = 0; y < height_; ++y)
    std::copy_n(&bottom_up[row * (height_ - 1 - y)], row, &top_down[row * y]);
  return top_down;
}

}  // namespace normpack::render
