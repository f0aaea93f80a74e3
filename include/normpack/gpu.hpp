// Shader decoders: what a GPU program needs to decode a codec's codes itself
// (in a vertex, fragment or compute shader, or an OpenCL kernel), with the
// bound that its output keeps. docs/gpu.md has the data layouts, examples
// for Vulkan, OpenGL and WebGL 2, and the derivation of gpu_allowance.
//
// The decoders are written once (shaders/ in the source tree, installed
// under share/normpack/shaders/) in a subset common to GLSL and OpenCL C; a
// per-language prelude maps it. ShaderDecoder::source is that prelude, the
// codec's constants and the decoder, ready to paste after the program's own
// #version line.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "normpack/codec.hpp"

namespace normpack::gpu {

enum class ShaderLanguage {
  glsl450,     // GLSL 4.50: Vulkan (glslang's VULKAN macro picks set = NORMPACK_SET) and OpenGL 4.3+
  glsl_es300,  // GLSL ES 3.00: WebGL 2 and OpenGL ES 3.0 (words in a R32UI texture)
  opencl_c,    // OpenCL C 1.2 (words in a __global const uint buffer)
};

// The R32UI texture of the GLSL ES words: this many texels a row, word i at
// texel (i % kTextureWidth, i / kTextureWidth). 2048 is the least
// GL_MAX_TEXTURE_SIZE that OpenGL ES 3.0 guarantees, so a table of up to
// 2048 * 2048 / 3 codes fits every conforming device.
constexpr std::uint32_t kTextureWidth = 2048;

struct ShaderDecoder {
  // Which decoder: "octahedral", "barycentric", "dense-barycentric" or
  // "table" (the subdivision, table and geodesic methods' stored directions).
  std::string decoder;
  // GLSL: "#version 450\n" or "#version 300 es\n", which must open the
  // program; empty for OpenCL C.
  std::string version;
  // Defines, prelude and decoder, with no #version and no entry point. It
  // declares
  //   GLSL:     vec3 normpack_decode(uint code)
  //   OpenCL C: float3 normpack_decode(uint code, __global const uint* normpack_words)
  // and, in GLSL 4.50 when `words` is not empty, the std430 buffer block
  // `NormpackWords { uint normpack_words[]; }` at set NORMPACK_SET
  // (Vulkan), binding NORMPACK_BINDING (both 0 unless defined before), in
  // GLSL ES 3.00 the `uniform highp usampler2D normpack_words`. Every name
  // it defines starts with normpack_, np_ or NP_. An invalid code decodes
  // to (0, 0, 0), as Codec::decode gives it.
  std::string source;
  // The constants of `source` (its #defines), name and value, in order: for
  // an application that assembles the installed files itself.
  std::vector<std::pair<std::string, std::string>> defines;
  // The data the decoder reads, 32-bit words (floats as their bits); empty
  // for the octahedral decoder. Layout per decoder: docs/gpu.md.
  std::vector<std::uint32_t> words;
  // Radians: every direction the shader decodes is within gpu_allowance of
  // the codec's direction(code), on any implementation that meets the
  // Vulkan, OpenGL, OpenGL ES or OpenCL full-profile precision rules, so
  // within error_bound() + gpu_allowance of any input that encodes to it.
  double gpu_allowance = 0;
  // True where the shader decode is the CPU decode bit for bit on such an
  // implementation (the table decoder; the others only in OpenCL built with
  // -cl-fp32-correctly-rounded-divide-sqrt, docs/gpu.md).
  bool bit_identical = false;
};

// Whether `codec` has a shader decoder: the methods octahedral,
// octahedral-precise, barycentric, dense-barycentric, subdivision, table and
// geodesic, as make_codec builds them (the lattice decoders take their base
// from the catalogue by the codec's base() name). O(1); thread-safe.
bool has_shader_decoder(const Codec& codec);

// The decoder of `codec` in `language`. Throws std::invalid_argument naming
// the codec where has_shader_decoder is false, or where the GLSL ES texture
// would need more than 2048 rows. Cost: O(faces) for the lattice decoders;
// O(codes) time and 12 bytes a code for a table (it decodes every code once:
// the 24-bit subdivision table is about 200 MB). Thread-safe.
ShaderDecoder make_shader_decoder(const Codec& codec, ShaderLanguage language);

// The installed shader files (prelude_*.glsl / .cl, lattice.glsl,
// octahedral.glsl, ...) by file name, as the library embeds them; empty for
// an unknown name. O(1); thread-safe.
std::string_view shader_file(std::string_view name);

}  // namespace normpack::gpu
