// What the GPU decode tests share, whatever API runs the shader: the codecs
// and codes each decoder is tried on, and the check of a device's output
// against the CPU decode and the bound.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "normpack/codec.hpp"
#include "normpack/gpu.hpp"
#include "normpack/research/catalogue.hpp"
#include "normpack/research/refine.hpp"
#include "test_support.hpp"

namespace normpack_gpu_test {

using normpack::Codec;
using normpack::CodecSpec;

// Every code below 2^bits (the invalid ones too: they must decode to zero).
inline std::vector<std::uint32_t> every_code(unsigned bits) {
  std::vector<std::uint32_t> codes(std::size_t{1} << bits);
  for (std::size_t c = 0; c < codes.size(); ++c) codes[c] = static_cast<std::uint32_t>(c);
  return codes;
}

// The codes where a decoder's arithmetic is at its edges: the corners and
// edges of its faces or grid, the last valid code and the first invalid one.
inline std::vector<std::uint32_t> edge_codes(const Codec& codec, const std::string& decoder) {
  std::vector<std::uint32_t> out;
  const unsigned bits = codec.bits();
  if (decoder == "octahedral") {
    const unsigned k = bits / 2;
    const std::int32_t s = (1 << (k - 1)) - 1;
    const std::uint32_t mask = static_cast<std::uint32_t>((std::uint64_t{1} << k) - 1);
    auto pack = [&](std::int32_t x, std::int32_t y) {
      return (static_cast<std::uint32_t>(x) & mask) | ((static_cast<std::uint32_t>(y) & mask) << k);
    };
    for (std::int32_t t = -s - 1; t <= s; ++t) {
      const std::int32_t fold = s - std::abs(t);
      for (std::int32_t other : {-s - 1, -s, 0, s, fold, -fold}) out.push_back(pack(t, other)), out.push_back(pack(other, t));
    }
  } else if (decoder == "barycentric") {
    const auto base = normpack::make_polyhedron(codec.base());
    const auto layout = *normpack::barycentric_layout_for_bits(base.faces.size(), bits);
    const std::uint32_t c = layout.coord_bits, d = layout.d;
    for (std::uint32_t f = 0; f < base.faces.size(); ++f)
      for (std::uint32_t t = 0; t <= d; ++t)
        for (auto [i, j] : {std::pair{t, 0u}, std::pair{0u, t}, std::pair{t, d - t}})
          out.push_back((f << 2 * c) | (i << c) | j);
  } else if (decoder == "dense-barycentric") {
    // Codes below V0 + E (d - 1) are the base vertices and edge points.
    const auto base = normpack::make_polyhedron(codec.base());
    const std::uint64_t faces = base.faces.size();
    const std::uint64_t d = std::llround(std::sqrt(2.0 * (codec.unique_normals() - 2) / faces));
    const std::uint64_t first_face = faces / 2 + 2 + 3 * faces / 2 * (d - 1), interior = (d - 1) * (d - 2) / 2;
    for (std::uint64_t c = 0; c < first_face; ++c) out.push_back(static_cast<std::uint32_t>(c));
    for (std::uint64_t f = 0; interior && f < faces; ++f)
      for (std::uint64_t s : {std::uint64_t{0}, std::uint64_t{1}, interior - 1})
        out.push_back(static_cast<std::uint32_t>(first_face + f * interior + s));
  } else {
    // A table: its first codes (the base vertices, the first levels).
    for (std::uint64_t c = 0; c < std::min<std::uint64_t>(codec.unique_normals(), 1u << 20); ++c)
      out.push_back(static_cast<std::uint32_t>(c));
  }
  const std::uint64_t top = bits == 32 ? 0xFFFFFFFFull : (std::uint64_t{1} << bits) - 1;
  for (std::uint64_t c : {codec.unique_normals() - 1, codec.unique_normals(), top, top - 1})
    if (c <= top) out.push_back(static_cast<std::uint32_t>(c));
  return out;
}

// At least `total` valid codes (4.2 M in the plain build): the edge codes,
// then uniformly random ones below 2^bits, the invalid ones among them kept
// (about half of the barycentric layout's: i + j > d).
inline std::vector<std::uint32_t> sampled_codes(const Codec& codec, const std::string& decoder, std::size_t total) {
  std::vector<std::uint32_t> codes = edge_codes(codec, decoder);
  std::size_t valid = 0;
  for (std::uint32_t c : codes) valid += codec.is_valid(c);
  std::mt19937_64 rng(0x5eed0000u + codec.bits());
  const std::uint64_t mask = codec.bits() == 32 ? 0xFFFFFFFFull : (std::uint64_t{1} << codec.bits()) - 1;
  while (valid < total) {
    const auto c = static_cast<std::uint32_t>(rng() & mask);
    codes.push_back(c);
    valid += codec.is_valid(c);
  }
  return codes;
}

// The codecs each decoder is tried on: every budget to 16 bits with every code, and 24 and 32 bits
// sampled (subdivision stops at 24, the table codec is 16 bits only).
struct Trial {
  CodecSpec spec;
  bool every = false;  // every code, else sampled
};
inline std::vector<Trial> trials(const std::string& decoder) {
  std::vector<Trial> out;
  auto add = [&](const std::string& method, const std::string& base, unsigned lo, std::vector<unsigned> sampled) {
    for (unsigned b = lo; b <= 16; ++b) out.push_back({{method, base, b}, true});
    for (unsigned b : sampled) out.push_back({{method, base, b}, false});
  };
  if (decoder == "octahedral") {
    add("octahedral", "", 4, {24, 32});
    out.push_back({{"octahedral-precise", "", 16}, true});
  } else if (decoder == "barycentric") {
    add("barycentric", "covering-34", 8, {24, 32});
    out.push_back({{"barycentric", "octahedron", 16}, true});
  } else if (decoder == "dense-barycentric") {
    add("dense-barycentric", "covering-34", 6, {24, 32});
    out.push_back({{"dense-barycentric", "covering-130", 16}, true});
    // The fewest faces, the most interior points a face (T near 2^30 at 32
    // bits): the triangular root's integers at their largest.
    out.push_back({{"dense-barycentric", "tetrahedron", 32}, false});
  } else {
    add("subdivision", "icosahedron", 5, {24});
    out.push_back({{"table", "lattice-115", 16}, true});
    out.push_back({{"geodesic", "covering-34", 16}, true});
  }
  return out;
}

// The least angle between two float directions, in double.
inline double angle(const double a[3], const double b[3]) {
  const double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2], cz = a[0] * b[1] - a[1] * b[0];
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

struct Outcome {
  double worst = 0;                  // largest angle from direction(code), radians
  std::size_t valid = 0, same_bits = 0;  // valid codes, and those decoded to the CPU's bits
  std::size_t failures = 0;          // codes that broke a rule below
};

// Checks a device's decode `got` (3 floats a code) of `codes`: every valid
// code within gpu_allowance of direction(code), every invalid code (0, 0, 0),
// and, for a bit-identical decoder (or `require_bits`), the CPU's bits.
// `report` false: count the failures in the outcome only (for the test
// that a broken decoder is caught).
inline Outcome check(const Codec& codec, const normpack::gpu::ShaderDecoder& dec, const std::vector<std::uint32_t>& codes,
                     const std::vector<float>& got, bool require_bits, const std::string& where, bool report = true) {
  Outcome o;
  std::vector<normpack::Float3> cpu(codes.size());
  codec.decode(codes, cpu);
  std::size_t failures = 0;
  for (std::size_t n = 0; n < codes.size(); ++n) {
    const float* g = &got[3 * n];
    const std::uint32_t code = codes[n];
    auto fail = [&](const std::string& what) {
      if (++failures <= 5 && report)
        ADD_FAILURE() << where << " " << codec.name() << " code " << code << ": " << what << " (device " << g[0]
                      << ", " << g[1] << ", " << g[2] << "; CPU " << cpu[n].x << ", " << cpu[n].y << ", " << cpu[n].z
                      << ")";
    };
    if (!codec.is_valid(code)) {
      if (g[0] != 0 || g[1] != 0 || g[2] != 0) fail("invalid code not decoded to zero");
      continue;
    }
    ++o.valid;
    const bool same = std::bit_cast<std::uint32_t>(g[0]) == std::bit_cast<std::uint32_t>(cpu[n].x) &&
                      std::bit_cast<std::uint32_t>(g[1]) == std::bit_cast<std::uint32_t>(cpu[n].y) &&
                      std::bit_cast<std::uint32_t>(g[2]) == std::bit_cast<std::uint32_t>(cpu[n].z);
    o.same_bits += same;
    if (!same && (require_bits || dec.bit_identical)) fail("not the CPU decode's bits");
    const normpack::Vec3 e = codec.direction(code);
    const double exact[3] = {e.x, e.y, e.z}, dev[3] = {g[0], g[1], g[2]};
    const double a = angle(exact, dev);
    const double length = std::sqrt(dev[0] * dev[0] + dev[1] * dev[1] + dev[2] * dev[2]);
    if (!(a <= dec.gpu_allowance)) fail("angle " + std::to_string(a) + " past gpu_allowance");
    if (!(std::abs(length - 1) <= 1e-6)) fail("length " + std::to_string(length));
    o.worst = std::max(o.worst, a);
  }
  if (report) EXPECT_EQ(failures, 0u) << where << " " << codec.name();
  o.failures = failures;
  return o;
}

// Random unit inputs, encoded on the CPU: the device's decode of their
// codes must lie within error_bound() + gpu_allowance of each input.
inline std::vector<normpack::Float3> random_normals(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  std::vector<normpack::Float3> out(n);
  for (auto& v : out) {
    do v = {g(rng), g(rng), g(rng)};
    while (v.x * v.x + v.y * v.y + v.z * v.z < 1e-4f);
  }
  return out;
}
inline double check_round_trip(const Codec& codec, const normpack::gpu::ShaderDecoder& dec,
                             const std::vector<normpack::Float3>& inputs, const std::vector<float>& got,
                             const std::string& where) {
  const double bound = codec.error_bound() + dec.gpu_allowance;
  std::size_t failures = 0;
  double worst = 0;
  for (std::size_t n = 0; n < inputs.size(); ++n) {
    const normpack::Vec3 in = normpack::to_vec3(inputs[n]);
    const double l = std::sqrt(in.x * in.x + in.y * in.y + in.z * in.z);
    const double a[3] = {in.x / l, in.y / l, in.z / l}, b[3] = {got[3 * n], got[3 * n + 1], got[3 * n + 2]};
    worst = std::max(worst, angle(a, b));
    if (!(angle(a, b) <= bound) && ++failures <= 5)
      ADD_FAILURE() << where << " " << codec.name() << " input " << n << ": " << angle(a, b) << " rad past "
                    << bound;
  }
  EXPECT_EQ(failures, 0u);
  return worst;
}

// One way of running a decoder on a device: `run` decodes `codes` with `dec`
// into 3 floats a code; `require_bits` asks for the CPU decode's bits.
struct Variant {
  std::string api;
  bool require_bits = false;
  std::function<std::vector<float>(const normpack::gpu::ShaderDecoder&, const std::vector<std::uint32_t>&)> run;
};

// The trials of one decoder with every code (`every`) or the sampled ones,
// through each variant (the codec, its decoder and its codes built once for
// all). Prints the largest angle measured
// (docs/gpu.md quotes it).
inline void run_trials(const std::string& decoder, bool every, normpack::gpu::ShaderLanguage language,
                       const std::vector<Variant>& variants) {
  const std::size_t sampled = 4'200'000 / normpack_test::scale();
  for (const Trial& t : trials(decoder)) {
    if (t.every != every) continue;
    std::unique_ptr<Codec> codec;
    try {
      codec = normpack::make_codec(t.spec);
    } catch (const std::invalid_argument&) {
      continue;  // a budget below the method's least
    }
    const auto dec = normpack::gpu::make_shader_decoder(*codec, language);
    ASSERT_EQ(dec.decoder, decoder);
    const auto codes = t.every ? every_code(codec->bits()) : sampled_codes(*codec, decoder, sampled);
    // The round trip from inputs, where error_bound() bounds the codec's own
    // encoder (plain octahedral rounds, and is not nearest); below 24 bits,
    // where error_bound() is cheap.
    const bool round_trip = codec->bits() <= 16 && codec->bound_covers_encoder();
    std::vector<normpack::Float3> inputs;
    std::vector<std::uint32_t> in_codes;
    if (round_trip) {
      inputs = random_normals(20000 / normpack_test::scale(), codec->bits());
      in_codes.resize(inputs.size());
      codec->encode(inputs, in_codes);
    }
    for (const Variant& v : variants) {
      const auto got = v.run(dec, codes);
      ASSERT_EQ(got.size(), 3 * codes.size());
      const Outcome o = check(*codec, dec, codes, got, v.require_bits, v.api);
      if (round_trip) {
        const double worst = check_round_trip(*codec, dec, inputs, v.run(dec, in_codes), v.api);
        std::printf("%s %-40s round trip of %zu inputs: largest %.6g rad, error_bound() + gpu_allowance %.6g\n",
                    v.api.c_str(), codec->name().c_str(), inputs.size(), worst,
                    codec->error_bound() + dec.gpu_allowance);
      }
      std::printf("%s %-40s %9zu codes (%s), %9zu valid, largest %.4g rad (allowance %.4g), CPU bits %.2f%%\n",
                  v.api.c_str(), codec->name().c_str(), codes.size(), t.every ? "every" : "sampled", o.valid, o.worst,
                  dec.gpu_allowance, o.valid ? 100.0 * o.same_bits / o.valid : 100.0);
    }
  }
}

// The checks can fail: octahedral:16 with one constant of its decoder
// changed (the fold's scale, NP_OCT_S + 1) must break them on most codes.
inline void check_broken_decoder_is_caught(
    const std::function<std::vector<float>(const normpack::gpu::ShaderDecoder&, const std::vector<std::uint32_t>&)>& run,
    normpack::gpu::ShaderLanguage language) {
  const auto codec = normpack::make_codec({"octahedral", "", 16});
  auto dec = normpack::gpu::make_shader_decoder(*codec, language);
  const std::string from = "int z = NP_OCT_S - ";
  const auto at = dec.source.find(from);
  ASSERT_NE(at, std::string::npos);
  dec.source.replace(at, from.size(), "int z = NP_OCT_S + 1 - ");
  const auto codes = every_code(16);
  const Outcome o = check(*codec, dec, codes, run(dec, codes), false, "broken", false);
  EXPECT_GT(o.failures, codes.size() / 2) << "a broken decoder passed on " << codes.size() - o.failures << " codes";
}

}  // namespace normpack_gpu_test
