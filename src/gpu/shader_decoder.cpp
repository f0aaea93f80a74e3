// The host side of the shader decoders (include/normpack/gpu.hpp): for a
// codec, the constants and words of its decoder in shaders/, assembled with
// the language's prelude. The constants and layouts follow docs/codes.md;
// the shader side states the same layout at its top.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include "gpu/embedded_shaders.hpp"
#include "normpack/gpu.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/refine.hpp"

namespace normpack::gpu {
namespace {

using Defines = std::vector<std::pair<std::string, std::string>>;

std::string u(std::uint64_t v) { return std::to_string(v) + "u"; }

void push_float(std::vector<std::uint32_t>& words, double v) {
  words.push_back(std::bit_cast<std::uint32_t>(static_cast<float>(v)));
}
void push_vertex(std::vector<std::uint32_t>& words, const Vec3& v) {
  push_float(words, v.x), push_float(words, v.y), push_float(words, v.z);
}

Triangle canonical(Triangle t) {
  std::sort(t.begin(), t.end());
  return t;
}

// The base as make_codec built it, from the catalogue by name (a codec of
// the research factories on another polyhedron is outside this contract).
Polyhedron base_of(const Codec& codec) { return make_polyhedron(codec.base()); }

void octahedral(const Codec& codec, Defines& defines) {
  const unsigned k = codec.bits() / 2;
  defines.emplace_back("NP_OCT_K", u(k));
  defines.emplace_back("NP_OCT_MASK", u((std::uint64_t{1} << k) - 1));
  defines.emplace_back("NP_OCT_S", std::to_string((1 << (k - 1)) - 1));
  defines.emplace_back("NP_OCT_FULL", 2 * k == 32 ? "1" : "0");
}

void barycentric(const Codec& codec, Defines& defines, std::vector<std::uint32_t>& words) {
  const Polyhedron base = base_of(codec);
  const auto layout = barycentric_layout_for_bits(base.faces.size(), codec.bits());
  if (!layout) throw std::invalid_argument("shader decoder of " + codec.name() + ": no barycentric layout");
  defines.emplace_back("NP_BARY_C", u(layout->coord_bits));
  defines.emplace_back("NP_BARY_MASK", u(layout->d));
  defines.emplace_back("NP_BARY_FACES", u(base.faces.size()));
  words.reserve(9 * base.faces.size());
  for (const Triangle& f : base.faces)
    for (std::uint32_t v : canonical(f)) push_vertex(words, base.vertices[v]);
}

void dense(const Codec& codec, Defines& defines, std::vector<std::uint32_t>& words) {
  const Polyhedron base = base_of(codec);
  const std::uint64_t faces = base.faces.size();
  // unique_normals() = F d^2 / 2 + 2 for every d the codec may have been built with.
  const std::uint64_t d2 = 2 * (codec.unique_normals() - 2) / faces;
  std::uint64_t d = static_cast<std::uint64_t>(std::llround(std::sqrt(static_cast<double>(d2))));
  if (d * d != d2 || faces * d * d / 2 + 2 != codec.unique_normals())
    throw std::invalid_argument("shader decoder of " + codec.name() + ": its code count is not F d^2 / 2 + 2");
  std::set<std::pair<std::uint32_t, std::uint32_t>> edge_set;
  for (const Triangle& f : base.faces)
    for (int s = 0; s < 3; ++s) {
      const std::uint32_t a = f[s], b = f[(s + 1) % 3];
      edge_set.emplace(std::min(a, b), std::max(a, b));
    }
  const std::uint64_t vertices = base.vertices.size(), edges = edge_set.size();
  const std::uint64_t edge_words = 3 * vertices, face_words = edge_words + 2 * edges;
  defines.emplace_back("NP_DENSE_D", u(d));
  defines.emplace_back("NP_DENSE_VERTICES", u(vertices));
  defines.emplace_back("NP_DENSE_EDGES", u(edges));
  defines.emplace_back("NP_DENSE_INTERIOR", u(d > 2 ? (d - 1) * (d - 2) / 2 : 0));
  defines.emplace_back("NP_DENSE_LAST", u(codec.unique_normals() - 1));
  defines.emplace_back("NP_DENSE_EDGE_WORDS", u(edge_words));
  defines.emplace_back("NP_DENSE_FACE_WORDS", u(face_words));
  defines.emplace_back("NP_DENSE_HAS_EDGES", d > 1 ? "1" : "0");
  defines.emplace_back("NP_DENSE_HAS_INTERIOR", d > 2 ? "1" : "0");
  words.reserve(face_words + 3 * faces);
  for (const Vec3& v : base.vertices) push_vertex(words, v);
  for (const auto& [p, q] : edge_set) words.push_back(p), words.push_back(q);
  for (const Triangle& f : base.faces)
    for (std::uint32_t v : canonical(f)) words.push_back(v);
}

void table(const Codec& codec, Defines& defines, std::vector<std::uint32_t>& words) {
  const std::uint64_t count = codec.unique_normals();
  defines.emplace_back("NP_TABLE_COUNT", u(count));
  std::vector<std::uint32_t> codes(count);
  for (std::uint64_t c = 0; c < count; ++c) codes[c] = static_cast<std::uint32_t>(c);
  // Float3 is three packed floats: the table's layout, so decode writes it.
  words.resize(3 * count);
  static_assert(sizeof(Float3) == 12);
  const DecodeReport r = codec.decode(
      codes, std::span<Float3>(reinterpret_cast<Float3*>(words.data()), static_cast<std::size_t>(count)));
  if (!r.ok())
    throw std::invalid_argument("shader decoder of " + codec.name() + ": code " + std::to_string(r.first_invalid) +
                                " below its code count is not valid");
}

const char* decoder_of(const std::string& method) {
  if (method == "octahedral" || method == "octahedral-precise") return "octahedral";
  if (method == "barycentric") return "barycentric";
  if (method == "dense-barycentric") return "dense-barycentric";
  if (method == "subdivision" || method == "table" || method == "geodesic") return "table";
  return nullptr;
}

}  // namespace

bool has_shader_decoder(const Codec& codec) { return decoder_of(codec.method()) != nullptr; }

std::string_view shader_file(std::string_view name) { return embedded_shader(name); }

ShaderDecoder make_shader_decoder(const Codec& codec, ShaderLanguage language) {
  const char* which = decoder_of(codec.method());
  if (!which) throw std::invalid_argument("no shader decoder for the " + codec.method() + " method (" + codec.name() + ")");
  ShaderDecoder out;
  out.decoder = which;
  std::vector<std::string> files;
  if (out.decoder == "octahedral") {
    octahedral(codec, out.defines);
    files = {"octahedral.glsl"};
  } else if (out.decoder == "barycentric") {
    barycentric(codec, out.defines, out.words);
    files = {"lattice.glsl", "barycentric.glsl"};
  } else if (out.decoder == "dense-barycentric") {
    dense(codec, out.defines, out.words);
    files = {"lattice.glsl", "dense_barycentric.glsl"};
  } else {
    table(codec, out.defines, out.words);
    files = {"table.glsl"};
  }
  out.defines.emplace_back("NP_HAS_WORDS", out.words.empty() ? "0" : "1");
  const char* prelude = nullptr;
  switch (language) {
    case ShaderLanguage::glsl450:
      out.version = "#version 450\n";
      prelude = "prelude_glsl450.glsl";
      break;
    case ShaderLanguage::glsl_es300:
      out.version = "#version 300 es\n";
      prelude = "prelude_glsl_es300.glsl";
      out.defines.emplace_back("NORMPACK_TEXTURE_WIDTH", u(kTextureWidth));
      if (out.words.size() > std::uint64_t{kTextureWidth} * kTextureWidth)
        throw std::invalid_argument("shader decoder of " + codec.name() + ": its " + std::to_string(out.words.size()) +
                                    " words need more than " + std::to_string(kTextureWidth) +
                                    " texture rows, past what OpenGL ES 3.0 guarantees");
      break;
    case ShaderLanguage::opencl_c:
      prelude = "prelude_opencl.cl";
      break;
  }
  for (const auto& [name, value] : out.defines) out.source += "#define " + name + " " + value + "\n";
  out.source += embedded_shader(prelude);
  for (const std::string& f : files) out.source += embedded_shader(f);
  // Every decoder rounds its float directions as Codec::float_allowance()
  // allows on the CPU; docs/gpu.md shows that the GPU's looser square root
  // and contraction move them by no more.
  out.gpu_allowance = codec.float_allowance();
  out.bit_identical = out.decoder == "table";
  return out;
}

}  // namespace normpack::gpu
