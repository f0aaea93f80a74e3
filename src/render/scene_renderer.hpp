// A mesh drawn offscreen through OpenGL ES 3.0 (gl_offscreen.hpp) with the
// scene's programs (scene.hpp): its normals decoded from their codes in the
// vertex shader, beside the original float normals.
//
// Thread safety: as gl_offscreen.hpp, one thread with the context current.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "normpack/gpu.hpp"
#include "normpack/vec3.hpp"
#include "render/gl_offscreen.hpp"
#include "render/scene.hpp"

namespace normpack::render {

class SceneRenderer {
 public:
  // Uploads the mesh once: positions and normals one per vertex, indices
  // three a triangle. Needs a current GlContext.
  SceneRenderer(std::span<const Vec3> positions, std::span<const Float3> normals,
                std::span<const std::uint32_t> indices);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // The codes (one per vertex) and the GLSL ES 3.00 decoder that the
  // following draws decode them with. Throws std::runtime_error when its
  // program does not compile or link.
  void set_codes(const gpu::ShaderDecoder& decoder, std::span<const std::uint32_t> codes);
  // A size x size image, RGBA rows from the top down; the background white
  // with alpha 0, the mesh's pixels alpha 255. `scale_deg` is the top of the
  // difference map's ramp. O(triangles + pixels).
  std::vector<std::uint8_t> draw(ShadeMode mode, const Camera& camera, int size, double scale_deg);

 private:
  GLuint vao_ = 0, buffers_[4] = {}, program_ = 0, words_ = 0;
  GLsizei index_count_ = 0;
};

}  // namespace normpack::render
