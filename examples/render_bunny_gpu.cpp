// Renders a mesh offscreen twice through OpenGL ES 3.0 (EGL, no window:
// Mesa's llvmpipe on a machine without a GPU): once with its normals
// decoded from 16- or 24-bit codes in the vertex shader (normpack's GLSL ES
// decoder, the WebGL 2 path), once with the same codes decoded on the CPU
// and uploaded as float normals, and compares the two images.
//
//   example_render_bunny_gpu MESH.ply [OUT_DIR]
//
// The colour of a pixel is its interpolated normal n as (n + 1) / 2 in
// 8 bits a channel. The two decodes differ by at most 2 gpu_allowance (a
// few 1e-7 radians), so the images may differ by rounding only: the program
// exits 1 if any channel differs by more than 1 (of 255) or if the mesh
// covers under 5% of the image, 77 (CTest's skip) where EGL has no display
// or OpenGL ES 3.0 context, 0 otherwise. With OUT_DIR it writes each image
// there as a PPM file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <normpack/normpack.hpp>

// The EGL context, programs, offscreen target and words texture, shared with
// `normpack render` (src/render/, its normpack_gl library).
#include "render/gl_offscreen.hpp"

namespace {

constexpr int kSize = 256;
constexpr int kSkip = 77;

const char* kFragment = R"(#version 300 es
precision highp float;
in vec3 normal;
out vec4 color;
void main() { color = vec4(normalize(normal) * 0.5 + 0.5, 1.0); }
)";
const char* kVertexCpu = R"(#version 300 es
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 cpu_normal;
out vec3 normal;
void main() { normal = cpu_normal; gl_Position = vec4(position, 1.0); }
)";
const char* kVertexGpuMain = R"(
layout(location = 0) in vec3 position;
layout(location = 1) in highp uint normal_code;
out vec3 normal;
void main() { normal = normpack_decode(normal_code); gl_Position = vec4(position, 1.0); }
)";

GLuint link(const std::string& vertex) {
  try {
    return normpack::render::link_program(vertex, kFragment);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    std::exit(1);
  }
}

struct Scene {
  std::vector<float> positions;  // x y z a vertex, in clip space
  std::vector<std::uint32_t> indices;
};

// One image of the scene: the normals either as codes for `decoder`, or as floats.
std::vector<unsigned char> render(const Scene& scene, GLuint program, const std::vector<std::uint32_t>* codes,
                                  const std::vector<normpack::Float3>* floats,
                                  const normpack::gpu::ShaderDecoder* decoder) {
  normpack::render::OffscreenTarget target(kSize, kSize);
  target.bind();
  glEnable(GL_DEPTH_TEST);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glUseProgram(program);

  GLuint vao, buffers[3], texture = 0;
  glGenVertexArrays(1, &vao);
  glBindVertexArray(vao);
  glGenBuffers(3, buffers);
  glBindBuffer(GL_ARRAY_BUFFER, buffers[0]);
  glBufferData(GL_ARRAY_BUFFER, scene.positions.size() * 4, scene.positions.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, buffers[1]);
  if (codes) {
    glBufferData(GL_ARRAY_BUFFER, codes->size() * 4, codes->data(), GL_STATIC_DRAW);
    glVertexAttribIPointer(1, 1, GL_UNSIGNED_INT, 0, nullptr);  // the I form: an integer attribute
  } else {
    glBufferData(GL_ARRAY_BUFFER, floats->size() * 12, floats->data(), GL_STATIC_DRAW);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  }
  glEnableVertexAttribArray(1);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers[2]);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, scene.indices.size() * 4, scene.indices.data(), GL_STATIC_DRAW);
  if (decoder && !decoder->words.empty()) {
    texture = normpack::render::upload_words_texture(decoder->words, normpack::gpu::kTextureWidth, 0);
    glUniform1i(glGetUniformLocation(program, "normpack_words"), 0);
  }
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(scene.indices.size()), GL_UNSIGNED_INT, nullptr);
  std::vector<unsigned char> pixels;
  try {
    pixels = target.read_rgba();
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    std::exit(1);
  }
  if (texture) glDeleteTextures(1, &texture);
  glDeleteBuffers(3, buffers);
  glDeleteVertexArrays(1, &vao);
  return pixels;
}

void write_ppm(const std::string& path, const std::vector<unsigned char>& rgba) {
  std::ofstream out(path, std::ios::binary);
  out << "P6\n" << kSize << " " << kSize << "\n255\n";
  for (int y = 0; y < kSize; ++y)  // read_rgba's rows run from the top
    for (int x = 0; x < kSize; ++x) out.write(reinterpret_cast<const char*>(&rgba[4 * (y * kSize + x)]), 3);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: %s MESH [OUT_DIR]\n", argv[0]);
    return 2;
  }
  const normpack::Mesh mesh = normpack::read_mesh(argv[1]);
  const std::vector<normpack::Float3> normals =
      mesh.has_normals() ? mesh.normals() : normpack::compute_vertex_normals(mesh).normals;
  std::string why;
  const auto context = normpack::render::GlContext::open(why);
  if (!context) {
    std::printf("SKIP: %s\n", why.c_str());
    return kSkip;
  }
  std::printf("OpenGL ES renderer: %s\n", context->renderer().c_str());

  // The mesh in clip space: centred, its largest extent 1.8, z flipped so that +z faces the viewer.
  Scene scene;
  const auto positions = mesh.positions();
  normpack::Vec3 lo = positions[0], hi = positions[0];
  for (const auto& p : positions) {
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  for (const auto& p : positions) {
    scene.positions.push_back(static_cast<float>(1.8 * (p.x - (lo.x + hi.x) / 2) / extent));
    scene.positions.push_back(static_cast<float>(1.8 * (p.y - (lo.y + hi.y) / 2) / extent));
    scene.positions.push_back(static_cast<float>(-1.8 * (p.z - (lo.z + hi.z) / 2) / extent));
  }
  for (const auto& t : mesh.triangles().vertices) scene.indices.insert(scene.indices.end(), t.begin(), t.end());
  const GLuint cpu_program = link(kVertexCpu);

  int status = 0;
  for (const char* spec : {"octahedral::16", "barycentric:covering-34:16", "dense-barycentric:covering-34:24",
                           "table:lattice-115:16"}) {
    const std::string s = spec;
    const auto first = s.find(':'), second = s.rfind(':');
    const auto codec = normpack::make_codec(
        {s.substr(0, first), s.substr(first + 1, second - first - 1), static_cast<unsigned>(std::stoul(s.substr(second + 1)))});
    std::vector<std::uint32_t> codes(normals.size());
    codec->encode(normals, codes);
    std::vector<normpack::Float3> decoded(codes.size());
    codec->decode(codes, decoded);
    const auto decoder = normpack::gpu::make_shader_decoder(*codec, normpack::gpu::ShaderLanguage::glsl_es300);
    const GLuint gpu_program = link(decoder.version + decoder.source + kVertexGpuMain);
    const auto gpu = render(scene, gpu_program, &codes, nullptr, &decoder);
    const auto cpu = render(scene, cpu_program, nullptr, &decoded, nullptr);
    glDeleteProgram(gpu_program);
    int worst = 0;
    std::size_t differing = 0, covered = 0;
    for (std::size_t i = 0; i < gpu.size(); i += 4) {
      int d = 0;
      for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(int{gpu[i + c]} - int{cpu[i + c]}));
      worst = std::max(worst, d);
      differing += d > 0;
      covered += cpu[i] || cpu[i + 1] || cpu[i + 2];
    }
    const double coverage = static_cast<double>(covered) / (kSize * kSize);
    std::printf("%-34s %zu vertices: %.1f%% of %dx%d pixels covered, %zu pixels differ, by at most %d of 255\n",
                codec->name().c_str(), normals.size(), 100 * coverage, kSize, kSize, differing, worst);
    if (worst > 1 || coverage < 0.05) status = 1;
    if (argc == 3) {
      write_ppm(std::string(argv[2]) + "/" + codec->method() + "-gpu.ppm", gpu);
      write_ppm(std::string(argv[2]) + "/" + codec->method() + "-cpu.ppm", cpu);
    }
  }
  return status;
}
