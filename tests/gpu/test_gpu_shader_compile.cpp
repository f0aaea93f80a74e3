// Every shader variant compiles: each decoder in GLSL 4.50 (vertex, fragment
// and compute stages, for Vulkan and for OpenGL, each validated by spirv-val)
// and in GLSL ES 3.00 (vertex and fragment; glslangValidator checks it, ES
// 3.00 has no SPIR-V target). Skips, naming it, without glslangValidator or spirv-val.
#include <gtest/gtest.h>

#include <cctype>
#include <string>
#include <vector>

#include "gpu/shader_tools.hpp"
#include "normpack/codec.hpp"
#include "normpack/gpu.hpp"

namespace {

using normpack::gpu::ShaderLanguage;
namespace t = normpack_gpu_test;

const char* kVertex450 = R"(
layout(location = 0) in uint normpack_code;
layout(location = 0) out vec3 normal;
void main() {
  normal = normpack_decode(normpack_code);
  gl_Position = vec4(normal, 1.0);
}
)";
const char* kFragment450 = R"(
layout(location = 0) flat in uint normpack_code;
layout(location = 0) out vec4 color;
void main() { color = vec4(normpack_decode(normpack_code) * 0.5 + 0.5, 1.0); }
)";
const char* kCompute450 = R"(
layout(local_size_x = 64) in;
layout(std430, binding = 1) readonly buffer Codes { uint codes[]; };
layout(std430, binding = 2) writeonly buffer Decoded { float decoded[]; };
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < uint(codes.length())) {
    vec3 n = normpack_decode(codes[i]);
    decoded[3u * i] = n.x;
    decoded[3u * i + 1u] = n.y;
    decoded[3u * i + 2u] = n.z;
  }
}
)";
const char* kVertexEs = R"(
layout(location = 0) in highp uint normpack_code;
out vec3 normal;
void main() {
  normal = normpack_decode(normpack_code);
  gl_Position = vec4(normal, 1.0);
}
)";
const char* kFragmentEs = R"(
flat in highp uint normpack_code;
out vec4 color;
void main() { color = vec4(normpack_decode(normpack_code) * 0.5 + 0.5, 1.0); }
)";

const std::vector<normpack::CodecSpec>& specs() {
  static const std::vector<normpack::CodecSpec> s{{"octahedral", "", 16},         {"octahedral", "", 32},
                                                  {"barycentric", "covering-34", 24}, {"dense-barycentric", "covering-34", 32},
                                                  {"dense-barycentric", "octahedron", 4}, {"table", "lattice-115", 16}};
  return s;
}

bool tools_missing() {
  return t::glslang_path().empty() || t::spirv_val_path().empty();
}
#define SKIP_WITHOUT_TOOLS()                                                                              \
  if (tools_missing())                                                                                    \
  GTEST_SKIP() << "needs glslangValidator (Debian glslang-tools) and spirv-val (Debian spirv-tools): found '" \
               << t::glslang_path() << "' and '" << t::spirv_val_path() << "'"

// One codec a test (each compiles six modules), named by its codec.
class gpu_shader_compile_glsl450 : public ::testing::TestWithParam<normpack::CodecSpec> {};

TEST_P(gpu_shader_compile_glsl450, every_stage_for_vulkan_and_opengl_validates) {
  SKIP_WITHOUT_TOOLS();
  int compiled = 0;
  {
    const auto& spec = GetParam();
    const auto codec = normpack::make_codec(spec);
    const auto dec = normpack::gpu::make_shader_decoder(*codec, ShaderLanguage::glsl450);
    for (auto [stage, body] : {std::pair{"vert", kVertex450}, {"frag", kFragment450}, {"comp", kCompute450}})
      for (auto [target, env] : {std::pair{"-V", "vulkan1.0"}, {"-G", "opengl4.5"}}) {
        std::string message;
        const auto spirv = t::compile_spirv(dec.version + dec.source + body, stage, target, message);
        ASSERT_FALSE(spirv.empty()) << codec->name() << " " << stage << " " << target << ":\n" << message;
        const auto dir = t::scratch_dir();
        { std::ofstream(dir / "s.spv", std::ios::binary).write(reinterpret_cast<const char*>(spirv.data()), spirv.size() * 4); }
        const int rc = t::run_tool("'" + t::spirv_val_path() + "' --target-env " + env + " '" + (dir / "s.spv").string() + "'",
                                   dir / "log", message);
        std::filesystem::remove_all(dir);
        EXPECT_EQ(rc, 0) << codec->name() << " " << stage << " " << target << ":\n" << message;
        ++compiled;
      }
  }
  EXPECT_EQ(compiled, 6);
}
INSTANTIATE_TEST_SUITE_P(Decoders, gpu_shader_compile_glsl450, ::testing::ValuesIn(specs()),
                         [](const auto& info) {
                           std::string n = info.param.name();
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(gpu_shader_compile, glsl_es300_vertex_and_fragment_compile) {
  SKIP_WITHOUT_TOOLS();
  for (const auto& spec : specs()) {
    const auto codec = normpack::make_codec(spec);
    const auto dec = normpack::gpu::make_shader_decoder(*codec, ShaderLanguage::glsl_es300);
    for (auto [stage, body] : {std::pair{"vert", kVertexEs}, {"frag", kFragmentEs}}) {
      const auto dir = t::scratch_dir();
      const auto src = dir / (std::string("s.") + stage);
      { std::ofstream(src) << dec.version + dec.source + body; }
      std::string message;
      const int rc = t::run_tool("'" + t::glslang_path() + "' '" + src.string() + "'", dir / "log", message);
      std::filesystem::remove_all(dir);
      EXPECT_EQ(rc, 0) << codec->name() << " " << stage << ":\n" << message;
    }
  }
}

// The check can fail: a decoder with a syntax error does not compile.
TEST(gpu_shader_compile, a_broken_decoder_is_caught) {
  SKIP_WITHOUT_TOOLS();
  const auto codec = normpack::make_codec({"octahedral", "", 16});
  auto dec = normpack::gpu::make_shader_decoder(*codec, ShaderLanguage::glsl450);
  const auto at = dec.source.find("int squares");
  ASSERT_NE(at, std::string::npos);
  dec.source.replace(at, 3, "itn");
  std::string message;
  EXPECT_TRUE(t::compile_spirv(dec.version + dec.source + kCompute450, "comp", "-V", message).empty());
}

// The installed files are the embedded ones.
TEST(gpu_shader_compile, embedded_files_are_the_shaders_folder) {
  for (const char* name : {"prelude_glsl450.glsl", "prelude_glsl_es300.glsl", "prelude_opencl.cl", "lattice.glsl",
                           "octahedral.glsl", "barycentric.glsl", "dense_barycentric.glsl", "table.glsl"}) {
    EXPECT_EQ(std::string(normpack::gpu::shader_file(name)),
              t::slurp(std::string(NORMPACK_SOURCE_DIR) + "/shaders/" + name))
        << name;
  }
  EXPECT_TRUE(normpack::gpu::shader_file("nonexistent.glsl").empty());
}

TEST(gpu_shader_compile, codecs_without_a_decoder_are_refused_by_name) {
  const auto codec = normpack::make_codec({"healpix", "", 16});
  EXPECT_FALSE(normpack::gpu::has_shader_decoder(*codec));
  try {
    normpack::gpu::make_shader_decoder(*codec, ShaderLanguage::glsl450);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("healpix"), std::string::npos) << e.what();
  }
}

}  // namespace
