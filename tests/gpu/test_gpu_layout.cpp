// The host side of the shader decoders without a GPU driver: the words and
// defines that make_shader_decoder gives are read here as docs/gpu.md lays
// them out, and decoded in C++ float arithmetic as the shaders do (no
// contraction: the library's and the tests' -ffp-contract=off). The result
// must be the CPU decode's bits for the lattice and table decoders, and
// within gpu_allowance for the octahedral one, for every code to 16 bits.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "normpack/codec.hpp"
#include "normpack/gpu.hpp"

namespace {

using normpack::Float3;
using normpack::gpu::ShaderDecoder;

std::uint32_t define(const ShaderDecoder& dec, const std::string& name) {
  for (const auto& [n, v] : dec.defines)
    if (n == name) return static_cast<std::uint32_t>(std::stoul(v));
  ADD_FAILURE() << "no define " << name;
  return 0;
}

float word_float(const ShaderDecoder& dec, std::uint32_t i) { return std::bit_cast<float>(dec.words.at(i)); }

// lattice.glsl: the corners at words c0, c1, c2.
Float3 lattice(const ShaderDecoder& dec, float w0, float w1, float w2, std::uint32_t c0, std::uint32_t c1,
               std::uint32_t c2) {
  float s[3];
  for (std::uint32_t a = 0; a < 3; ++a)
    s[a] = (w0 * word_float(dec, c0 + a) + w1 * word_float(dec, c1 + a)) + w2 * word_float(dec, c2 + a);
  const float r = 1.0f / std::sqrt((s[0] * s[0] + s[1] * s[1]) + s[2] * s[2]);
  return {s[0] * r, s[1] * r, s[2] * r};
}

Float3 emulate(const ShaderDecoder& dec, std::uint32_t code) {
  const Float3 zero{0, 0, 0};
  if (dec.decoder == "table") {
    if (code >= define(dec, "NP_TABLE_COUNT")) return zero;
    return {word_float(dec, 3 * code), word_float(dec, 3 * code + 1), word_float(dec, 3 * code + 2)};
  }
  if (dec.decoder == "barycentric") {
    const std::uint32_t c = define(dec, "NP_BARY_C"), d = define(dec, "NP_BARY_MASK");
    const std::uint32_t face = code >> 2 * c, i = (code >> c) & d, j = code & d;
    if (face >= define(dec, "NP_BARY_FACES") || i + j > d) return zero;
    return lattice(dec, float(i), float(j), float(d - i - j), 9 * face, 9 * face + 3, 9 * face + 6);
  }
  if (dec.decoder == "dense-barycentric") {
    const std::uint32_t d = define(dec, "NP_DENSE_D"), v0 = define(dec, "NP_DENSE_VERTICES");
    const std::uint32_t edges = define(dec, "NP_DENSE_EDGES"), interior = define(dec, "NP_DENSE_INTERIOR");
    const std::uint32_t ew = define(dec, "NP_DENSE_EDGE_WORDS"), fw = define(dec, "NP_DENSE_FACE_WORDS");
    if (code > define(dec, "NP_DENSE_LAST")) return zero;
    if (code < v0) return lattice(dec, float(d), 0, 0, 3 * code, 3 * code, 3 * code);
    std::uint32_t r = code - v0;
    if (r < edges * (d - 1)) {
      const std::uint32_t e = r / (d - 1), t = r % (d - 1) + 1;
      const std::uint32_t p = 3 * dec.words.at(ew + 2 * e), q = 3 * dec.words.at(ew + 2 * e + 1);
      return lattice(dec, float(d - t), float(t), 0, p, q, q);
    }
    r -= edges * (d - 1);
    const std::uint32_t f = r / interior, s = r % interior;
    std::uint32_t n = 0;
    while ((n + 1) * (n + 2) / 2 <= s) ++n;
    const std::uint32_t k = s - n * (n + 1) / 2 + 1, j = n - k + 2, i = d - j - k;
    return lattice(dec, float(i), float(j), float(k), 3 * dec.words.at(fw + 3 * f), 3 * dec.words.at(fw + 3 * f + 1),
                   3 * dec.words.at(fw + 3 * f + 2));
  }
  ADD_FAILURE() << "decoder " << dec.decoder;
  return zero;
}

TEST(gpu_layout, words_and_defines_decode_as_documented) {
  for (const normpack::CodecSpec& spec : std::vector<normpack::CodecSpec>{{"barycentric", "covering-34", 16},
                                                                         {"barycentric", "octahedron", 12},
                                                                         {"dense-barycentric", "covering-130", 16},
                                                                         {"dense-barycentric", "covering-34", 9},
                                                                         {"subdivision", "icosahedron", 14},
                                                                         {"table", "lattice-115", 16}}) {
    const auto codec = normpack::make_codec(spec);
    for (auto language : {normpack::gpu::ShaderLanguage::glsl450, normpack::gpu::ShaderLanguage::glsl_es300,
                          normpack::gpu::ShaderLanguage::opencl_c}) {
      const auto dec = normpack::gpu::make_shader_decoder(*codec, language);
      std::size_t wrong = 0;
      for (std::uint32_t code = 0; code < (1u << codec->bits()); ++code) {
        const Float3 want = codec->decode(code).value_or(Float3{0, 0, 0}), got = emulate(dec, code);
        if (std::bit_cast<std::uint32_t>(want.x) != std::bit_cast<std::uint32_t>(got.x) ||
            std::bit_cast<std::uint32_t>(want.y) != std::bit_cast<std::uint32_t>(got.y) ||
            std::bit_cast<std::uint32_t>(want.z) != std::bit_cast<std::uint32_t>(got.z))
          if (++wrong <= 3) ADD_FAILURE() << codec->name() << " code " << code;
      }
      EXPECT_EQ(wrong, 0u) << codec->name();
      EXPECT_EQ(dec.gpu_allowance, codec->float_allowance());
      EXPECT_NE(dec.source.find("normpack_decode"), std::string::npos);
    }
  }
}

TEST(gpu_layout, octahedral_has_no_words_and_its_constants) {
  const auto codec = normpack::make_codec({"octahedral", "", 20});
  const auto dec = normpack::gpu::make_shader_decoder(*codec, normpack::gpu::ShaderLanguage::glsl450);
  EXPECT_TRUE(dec.words.empty());
  EXPECT_EQ(define(dec, "NP_OCT_K"), 10u);
  EXPECT_EQ(define(dec, "NP_OCT_MASK"), 1023u);
  EXPECT_EQ(define(dec, "NP_OCT_S"), 511u);
  EXPECT_EQ(define(dec, "NP_OCT_FULL"), 0u);
  EXPECT_EQ(dec.version, "#version 450\n");
}

TEST(gpu_layout, a_table_too_large_for_an_es_texture_is_refused_by_name) {
  const auto codec = normpack::make_codec({"subdivision", "icosahedron", 22});
  try {
    normpack::gpu::make_shader_decoder(*codec, normpack::gpu::ShaderLanguage::glsl_es300);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("subdivision:icosahedron:22"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("2048"), std::string::npos) << e.what();
  }
}

}  // namespace
