// OpenGL ES 3.0 offscreen, through EGL with no window or display server
// (Mesa's surfaceless platform; llvmpipe renders on the CPU where there is no
// GPU): what the render example and `normpack render` both need to draw with
// normals decoded in the vertex shader.
//
// Thread safety: a context is current on the thread that opened it; every
// other call here needs that context current, so all of them belong to one
// thread.
#pragma once

#include <GLES3/gl3.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace normpack::render {

// A surfaceless OpenGL ES 3.0 context, current on the calling thread until
// destroyed.
class GlContext {
 public:
  // The context, or nullopt with `why` saying what is missing (no EGL
  // display: Debian libegl-mesa0 and libgl1-mesa-dri; no ES 3.0 context).
  static std::unique_ptr<GlContext> open(std::string& why);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;
  std::string renderer() const;  // GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"

 private:
  GlContext() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
};

// A linked program of the two sources. Throws std::runtime_error with the
// compiler's or linker's log.
GLuint link_program(const std::string& vertex_source, const std::string& fragment_source);

// The decoder words as the GLSL ES decoders read them: an R32UI texture of
// `texture_width` texels a row (normpack::gpu::kTextureWidth), word i at
// texel (i % width, i / width), nearest filtering, bound to texture unit
// `unit`. 0 (no texture) for no words. O(words).
GLuint upload_words_texture(std::span<const std::uint32_t> words, std::uint32_t texture_width, int unit = 0);

// A colour (RGBA8) and depth (24-bit) framebuffer of width x height,
// bound (with its viewport) by bind().
class OffscreenTarget {
 public:
  OffscreenTarget(int width, int height);  // throws std::runtime_error if incomplete
  ~OffscreenTarget();
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;
  void bind() const;
  // The pixels, RGBA, rows from the top of the image down. Throws
  // std::runtime_error if OpenGL reports an error.
  std::vector<std::uint8_t> read_rgba() const;
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  GLuint fbo_ = 0, colour_ = 0, depth_ = 0;
};

}  // namespace normpack::render
