#include "render/scene_renderer.hpp"

#include <stdexcept>

namespace normpack::render {

SceneRenderer::SceneRenderer(std::span<const Vec3> positions, std::span<const Float3> normals,
                             std::span<const std::uint32_t> indices)
    : index_count_(static_cast<GLsizei>(indices.size())) {
  if (normals.size() != positions.size())
    throw std::invalid_argument("SceneRenderer: " + std::to_string(normals.size()) + " normals for " +
                                std::to_string(positions.size()) + " vertices");
  std::vector<float> xyz;
  xyz.reserve(3 * positions.size());
  for (const Vec3& p : positions) {
    xyz.push_back(static_cast<float>(p.x));
    xyz.push_back(static_cast<float>(p.y));
    xyz.push_back(static_cast<float>(p.z));
  }
  glGenVertexArrays(1, &vao_);
  glBindVertexArray(vao_);
  glGenBuffers(4, buffers_);
  glBindBuffer(GL_ARRAY_BUFFER, buffers_[0]);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(xyz.size() * 4), xyz.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, buffers_[1]);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(normals.size() * sizeof(Float3)), normals.data(),
               GL_STATIC_DRAW);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(Float3), nullptr);
  glEnableVertexAttribArray(1);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers_[3]);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * 4), indices.data(),
               GL_STATIC_DRAW);
}

SceneRenderer::~SceneRenderer() {
  if (program_) glDeleteProgram(program_);
  if (words_) glDeleteTextures(1, &words_);
  glDeleteBuffers(4, buffers_);
  glDeleteVertexArrays(1, &vao_);
}

void SceneRenderer::set_codes(const gpu::ShaderDecoder& decoder, std::span<const std::uint32_t> codes) {
  const GLuint program = link_program(vertex_shader(decoder), fragment_shader());
  if (program_) glDeleteProgram(program_);
  program_ = program;
  if (words_) glDeleteTextures(1, &words_);
  words_ = upload_words_texture(decoder.words, gpu::kTextureWidth, 0);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, buffers_[2]);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(codes.size() * 4), codes.data(), GL_STATIC_DRAW);
  glVertexAttribIPointer(2, 1, GL_UNSIGNED_INT, 0, nullptr);  // the I form: an integer attribute
  glEnableVertexAttribArray(2);
}

std::vector<std::uint8_t> SceneRenderer::draw(ShadeMode mode, const Camera& camera, int size, double scale_deg) {
  if (!program_) throw std::logic_error("SceneRenderer::draw before set_codes");
  OffscreenTarget target(size, size);
  target.bind();
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glClearColor(1, 1, 1, 0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(program_);
  glUniformMatrix4fv(glGetUniformLocation(program_, "scene_view_projection"), 1, GL_FALSE,
                     camera.view_projection.data());
  glUniform3fv(glGetUniformLocation(program_, "scene_eye"), 1, camera.eye.data());
  glUniform1i(glGetUniformLocation(program_, "scene_mode"), static_cast<int>(mode));
  glUniform1f(glGetUniformLocation(program_, "scene_scale_deg"), static_cast<float>(scale_deg));
  if (words_) {
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, words_);
    glUniform1i(glGetUniformLocation(program_, "normpack_words"), 0);
  }
  glBindVertexArray(vao_);
  glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
  return target.read_rgba();
}

}  // namespace normpack::render
